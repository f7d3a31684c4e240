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
