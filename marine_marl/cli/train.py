"""``marine-marl train`` and ``marine-marl plot-training``."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from marine_marl.errors import InputError, read_yaml_mapping

ALGOS = ("ppo-gru", "ppo-lstm", "ppo-mlp", "ddpg")
SECTIONS = ("waters", "learner")


def read_training_config(path, algo: str):
    """A training config file (None: all defaults): ``waters`` as a TrainingWatersConfig and ``learner``, the
    algorithm's settings, checked; an InputError names the file and the key path (``learner.gamma``)."""
    from pydantic import ValidationError

    from marine_marl.env.training import TrainingWatersConfig
    from marine_marl.learning.checkpoint import located, make_config

    doc = {} if path is None else read_yaml_mapping(path, "training config")
    for key in doc:
        if key not in SECTIONS:
            raise InputError(
                f"unknown section; a training config has {' and '.join(SECTIONS)}", file=str(path), key=str(key)
            )
    waters, learner = ({} if doc.get(k) is None else doc[k] for k in SECTIONS)
    try:
        wcfg = TrainingWatersConfig.model_validate(waters)
    except ValidationError as e:
        raise located(e, TrainingWatersConfig, path, "waters") from None
    try:
        make_config(algo, learner)
    except InputError as e:
        raise InputError(e.problem, file=str(path), key="learner" + (f".{e.key}" if e.key else "")) from None
    return wcfg, learner


@click.command()
@click.option("--algo", required=True, type=click.Choice(ALGOS), help="Learner.")
@click.option(
    "--config",
    "config_path",
    type=click.Path(dir_okay=False, exists=True),
    help="YAML with 'waters' (training waters) and 'learner' (hyperparameters) sections; 'marine-marl config show' "
    "prints every setting.",
)
@click.option("--steps", default=2_000_000, show_default=True, help="Environment steps in all.")
@click.option("--seed", default=0, show_default=True, help="Seed of the waters, the networks and the sampling.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False), help="Run folder.")
@click.option("--resume", is_flag=True, help="Continue the run in OUT from its checkpoint.")
@click.option(
    "--agents",
    type=click.Choice(["own", "all"]),
    help="Which ships learn (overrides the config's waters.agents): 'own', the own ship among scripted TSs; 'all', "
    "every ship on one shared policy. Steps then count agent-steps.",
)
def train(algo, config_path, steps, seed, out_dir, resume, agents):
    """Train a policy in generated restricted waters (§4.2); logs, TensorBoard and checkpoint.pt in OUT."""
    from marine_marl.env.training import training_env
    from marine_marl.learning.train import train as run_training

    wcfg, learner = read_training_config(config_path, algo)
    if agents is not None:
        from pydantic import ValidationError

        try:
            wcfg = type(wcfg).model_validate({**wcfg.model_dump(), "agents": agents})
        except ValidationError as e:
            raise InputError(e.errors()[0]["msg"], file=str(config_path), key="--agents") from None
    result = run_training(
        algo, lambda: training_env(wcfg, seed), steps, seed=seed, out_dir=out_dir, config=learner, resume=resume
    )
    last = result["last"] or {}
    click.echo(
        f"{algo}: {result['env_steps']:,} env steps, {result['iteration']} iteration"
        f"{'' if result['iteration'] == 1 else 's'}; last mean episode "
        f"reward {last.get('episode_reward_mean', float('nan')):.1f}, success "
        f"{last.get('success_rate', float('nan')):.2f}; checkpoint {result['checkpoint']}"
    )
    if result["stopped_by"] is not None:  # saved, but short of --steps: a caller must not take it as done
        import signal

        sys.exit(128 + signal.Signals[result["stopped_by"]].value)


@click.command("plot-training")
@click.argument("run_dirs", nargs=-1, required=True, type=click.Path(file_okay=False, exists=True))
@click.option("-o", "--out", "out_path", default="training.png", show_default=True, type=click.Path(dir_okay=False))
def plot_training(run_dirs, out_path):
    """Average episode reward against environment steps (Fig. 8): runs grouped by algorithm, mean and spread over
    seeds, and where each settles by the Table 7 experiment's criterion (marine_marl/learning/convergence.py)."""
    from marine_marl.viz.training_plot import plot_training as plot

    summary = plot([Path(d) for d in run_dirs], out_path)
    for algo, s in summary.items():
        click.echo(
            f"{algo}: {s['runs']} run(s), {s['iterations']} iterations, converged at "
            f"{s['converged_at'] if s['converged_at'] is not None else 'none: ' + s['not_converged_because']}"
        )
    click.echo(f"wrote {out_path}")
