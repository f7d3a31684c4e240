"""``marine-marl config show``: every setting of training (or, with ``--env``, of the environment) with its default
and description, as commented YAML: a user's starting file for ``train --config`` (or ``--env``)."""

from __future__ import annotations

import textwrap
from typing import Literal, get_args, get_origin

import click

from marine_marl.cli.train import ALGOS
from marine_marl.controllers import SCRIPTED

WIDTH = 100  # of the comment lines


def commented_yaml(model, indent: int = 0) -> list[str]:
    """The fields of the pydantic ``model`` as YAML lines, each after its description as comment lines; a nested
    model is a nested mapping, a tuple a flow list, None null."""
    from pydantic import BaseModel

    data, pad, lines = model.model_dump(mode="json"), " " * indent, []
    for name, field in type(model).model_fields.items():
        about = field.description or ""
        if get_origin(field.annotation) is Literal:
            about += f" One of: {', '.join(map(str, get_args(field.annotation)))}."
        lines += _comment(about, indent)
        value = getattr(model, name)
        if isinstance(value, BaseModel):
            lines += [f"{pad}{name}:", *commented_yaml(value, indent + 2)]
        else:
            lines.append(f"{pad}{name}: {_flow(data[name])}")
    return lines


def _comment(text: str, indent: int = 0) -> list[str]:
    return [f"{' ' * indent}# {line}" for line in textwrap.wrap(text, WIDTH - indent - 2)]


def _flow(value) -> str:
    import yaml

    return (
        yaml.safe_dump(value, default_flow_style=True, sort_keys=False, width=1_000_000).removesuffix("\n...\n").strip()
    )


def show_text(algo: str = "ppo-gru", env: bool = False, controller: str | None = None) -> str:
    """What ``config show`` prints: the training tree (``waters``, ``learner`` for ``algo``), the EnvConfig tree, or
    a scripted controller's settings as a scenario ship's ``controller`` mapping."""
    from marine_marl.env.config import EnvConfig
    from marine_marl.env.training import TrainingWatersConfig
    from marine_marl.learning.checkpoint import make_config

    keep = "Keep the settings you change; a missing one takes its default."
    if controller is not None:
        return _text(
            _comment(f"The {controller} controller's settings, for a ship of a scenario file. {keep}"),
            ["controller:", f"  name: {controller}"],
            _controller_yaml(controller),
        )
    if env:
        return _text(
            _comment(
                "Every environment setting with its default, for --env FILE (run, evaluate, benchmark, reproduce). "
                + keep
            ),
            commented_yaml(EnvConfig()),
        )
    learner = make_config(algo, {})
    return _text(
        _comment(f"Every training setting with its default, for marine-marl train --algo {algo} --config FILE. {keep}"),
        _comment(
            "The training waters (TrainingWatersConfig): generated restricted waters, their ships and goals (§4.2)."
        ),
        ["waters:"],
        commented_yaml(TrainingWatersConfig(), 2),
        _comment(f"The {algo} learner's hyperparameters ({type(learner).__name__})."),
        ["learner:"],
        commented_yaml(learner, 2),
    )


def _controller_yaml(name: str) -> list[str]:
    """A scripted controller's settings: its own config's fields, then each other config under its parameter."""
    from marine_marl.controllers import settings_models

    (_, own), *others = settings_models(name)
    lines = commented_yaml(own(), 2)
    for param, model in others:
        lines += [*_comment((model.__doc__ or model.__name__).strip().split("\n")[0], 2), f"  {param}:"]
        lines += commented_yaml(model(), 4)
    return lines


def _text(*parts: list[str]) -> str:
    return "\n".join(line for part in parts for line in part) + "\n"


@click.group()
def config():
    """The settings of the environment and of training."""


@config.command()
@click.option(
    "--algo",
    type=click.Choice(ALGOS),
    default="ppo-gru",
    show_default=True,
    help="Learner whose settings fill the 'learner' section.",
)
@click.option("--env", "env", is_flag=True, help="Only the environment's settings (EnvConfig): an --env file.")
@click.option(
    "--controller",
    type=click.Choice(list(SCRIPTED)),
    help="Only a scripted controller's settings, as a scenario ship's 'controller' mapping.",
)
def show(algo, env, controller):
    """Print every setting with its default and description as commented YAML, a starting file for train --config."""
    click.echo(show_text(algo, env, controller), nl=False)
