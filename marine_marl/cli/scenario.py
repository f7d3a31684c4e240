"""``marine-marl scenario``: validate, show, plot and describe scenario files."""

from __future__ import annotations

import json
import sys

import click

from marine_marl.errors import ScenarioError


@click.group()
def scenario():
    """Work with scenario files."""


@scenario.command()
@click.argument("paths", nargs=-1, required=True, type=click.Path(dir_okay=False))
def validate(paths):
    """Check scenario files; print every problem with file, key and line. Exit 1 if any is invalid."""
    from marine_marl.scenario import load_scenario

    failed = 0
    for p in paths:
        try:
            sc = load_scenario(p)
        except ScenarioError as e:
            failed += 1
            for err in e.errors:
                click.echo(f"error: {err.format()}", err=True)
        else:
            click.echo(f"ok: {p} ({sc.name}, {len(sc.ships)} ships)")
    sys.exit(1 if failed else 0)


@scenario.command()
@click.argument("path", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the normalised scenario as JSON.")
def show(path, as_json):
    """Print the normalised scenario (defaults filled in, headings computed)."""
    from marine_marl.scenario import load_scenario

    sc = load_scenario(path)
    doc = sc.model_dump(mode="json")
    if as_json:
        click.echo(json.dumps(doc, indent=2))
        return
    click.echo(f"{sc.name}: {sc.description}".rstrip(": "))
    click.echo(f"map: {sc.map or 'open water'}  origin: {doc['origin']}  dt: {sc.dt_s} s  max steps: {sc.max_steps}")
    for s in sc.ships:
        click.echo(
            f"  {s.id:6s} {s.role:6s} {s.vessel:8s} start {list(s.start)} goal {list(s.goal)} "
            f"heading {s.heading_deg:.1f} deg  {s.speed_kn} kn  {s.controller}"
        )


@scenario.command()
@click.argument("path", type=click.Path(dir_okay=False))
@click.option("-o", "--out", required=True, type=click.Path(dir_okay=False), help="PNG file to write.")
def plot(path, out):
    """Draw the chart, ships, headings, routes and ids."""
    from marine_marl.scenario import load_scenario
    from marine_marl.viz.scenario_plot import plot_scenario

    plot_scenario(load_scenario(path), out)
    click.echo(f"wrote {out}")


@scenario.command()
def schema():
    """Print the JSON Schema of scenario files (for editor completion and checking)."""
    from marine_marl.scenario.schema import json_schema

    click.echo(json.dumps(json_schema(), indent=2))
