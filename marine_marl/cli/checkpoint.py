"""``marine-marl checkpoint``: changes to a trained checkpoint that training then goes on from."""

from __future__ import annotations

import click


@click.group()
def checkpoint():
    """Trained checkpoints (``marine-marl train``'s checkpoint.pt, policies/*.pt)."""


@checkpoint.command("add-contacts")
@click.argument("src", type=click.Path(dir_okay=False, exists=True))
@click.argument("dst", type=click.Path(dir_okay=False))
def add_contacts(src, dst):
    """Write to DST the PPO checkpoint SRC widened to see the radar contacts, every new weight zero: it acts as SRC
    until ``marine-marl train --resume`` with ``contacts: true`` teaches it to use them (experiments/ppo_gru/train.sh,
    before the eighth stage)."""
    from marine_marl.learning.surgery import add_contacts as widen

    layout = widen(src, dst)
    click.echo(f"{dst}: layout {layout.name}, {layout.obs_dim} observations")


@checkpoint.command("central-critic")
@click.argument("src", type=click.Path(dir_okay=False, exists=True))
@click.argument("dst", type=click.Path(dir_okay=False))
@click.option("--critic-ships", type=click.IntRange(min=1), default=6, show_default=True, help="Other ships it sees.")
def central_critic(src, dst, critic_ships):
    """Write to DST the PPO checkpoint SRC with a centralised critic (MAPPO; ``critic: central``), every weight from
    the critic's state zero: its values are SRC's until ``marine-marl train --resume`` trains it on."""
    from marine_marl.learning.surgery import central_critic as widen

    n = widen(src, dst, critic_ships)
    click.echo(f"{dst}: critic central, {n} inputs of state beside the torso's features")
