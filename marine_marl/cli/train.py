"""``marine-marl train`` and ``marine-marl plot-training``."""

from __future__ import annotations

from pathlib import Path

import click

from marine_marl.errors import InputError, read_yaml_mapping

ALGOS = ("ppo-gru", "ppo-lstm", "ppo-mlp", "ddpg")


def _read_config(path) -> tuple[dict, dict]:
    """A training config file: ``waters`` (TrainingWatersConfig fields) and ``learner`` (PPO or DDPG settings)."""
    if path is None:
        return {}, {}
    doc = read_yaml_mapping(path, "training config")
    if set(doc) - {"waters", "learner"}:
        raise InputError("a training config has the keys 'waters' and 'learner' only", file=str(path))
    return doc.get("waters") or {}, doc.get("learner") or {}


@click.command()
@click.option("--algo", required=True, type=click.Choice(ALGOS), help="Learner.")
@click.option(
    "--config",
    "config_path",
    type=click.Path(dir_okay=False, exists=True),
    help="YAML with 'waters' (training waters) and 'learner' (hyperparameters) sections.",
)
@click.option("--steps", default=2_000_000, show_default=True, help="Environment steps in all.")
@click.option("--seed", default=0, show_default=True, help="Seed of the waters, the networks and the sampling.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False), help="Run folder.")
@click.option("--resume", is_flag=True, help="Continue the run in OUT from its checkpoint.")
def train(algo, config_path, steps, seed, out_dir, resume):
    """Train an own-ship policy in generated restricted waters (§4.2); logs, TensorBoard and checkpoint.pt in OUT."""
    from pydantic import ValidationError

    from marine_marl.env.training import TrainingWatersConfig, training_env
    from marine_marl.learning.train import train as run_training

    waters, learner = _read_config(config_path)
    try:
        wcfg = TrainingWatersConfig.model_validate(waters)
    except ValidationError as e:
        err = e.errors()[0]
        raise InputError(err["msg"], file=config_path, key="waters." + ".".join(map(str, err["loc"]))) from None
    result = run_training(
        algo, lambda: training_env(wcfg, seed), steps, seed=seed, out_dir=out_dir, config=learner, resume=resume
    )
    last = result["last"] or {}
    click.echo(
        f"{algo}: {result['env_steps']:,} env steps, {result['iteration']} iterations; last mean episode "
        f"reward {last.get('episode_reward_mean', float('nan')):.1f}, success "
        f"{last.get('success_rate', float('nan')):.2f}; checkpoint {result['checkpoint']}"
    )


@click.command("plot-training")
@click.argument("run_dirs", nargs=-1, required=True, type=click.Path(file_okay=False, exists=True))
@click.option("-o", "--out", "out_path", default="training.png", show_default=True, type=click.Path(dir_okay=False))
def plot_training(run_dirs, out_path):
    """Average episode reward against iterations (Fig. 8): runs grouped by algorithm, mean and spread over seeds."""
    from marine_marl.viz.training_plot import plot_training as plot

    summary = plot([Path(d) for d in run_dirs], out_path)
    for algo, s in summary.items():
        click.echo(
            f"{algo}: {s['runs']} run(s), {s['iterations']} iterations, converged at "
            f"{s['converged_at'] if s['converged_at'] is not None else 'not converged'}"
        )
    click.echo(f"wrote {out_path}")
