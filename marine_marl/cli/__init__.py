"""The ``marine-marl`` command. Thin: each subcommand parses its arguments and calls the parts that do the work."""

from __future__ import annotations

import sys

import click

from marine_marl.errors import MarineMarlError


class _Main(click.Group):
    """Reports the project's own errors as plain messages with exit 1, never as tracebacks."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except MarineMarlError as e:
            click.echo(f"error: {e}", err=True)
            sys.exit(1)


@click.group(cls=_Main)
@click.version_option(package_name="marine-marl")
def main():
    """Multi-agent collision avoidance of unmanned surface vehicles in restricted waters."""


def _register():
    from marine_marl.cli.bench import bench
    from marine_marl.cli.checkpoint import checkpoint
    from marine_marl.cli.config import config
    from marine_marl.cli.run import benchmark, evaluate, reproduce, run
    from marine_marl.cli.scenario import scenario
    from marine_marl.cli.train import plot_training, train
    from marine_marl.cli.vessel import vessel

    for command in (scenario, run, evaluate, benchmark, reproduce, train, plot_training, vessel, bench, config):
        main.add_command(command)
    main.add_command(checkpoint)


_register()
