"""The observation/action layout: what a policy's inputs and outputs mean, and the check that a checkpoint fits an
environment. Dependency-free (numpy and the error type), so that the environment, the learners and the controllers
all read it without importing each other.

Layout ids: ``OBS_LAYOUT:n`` is Eq. 15-16's observation, n radar lengths (nm) then ``N_OS_STATE`` numbers
[δ deg, v kn, ψ error deg, d nm, D]; ``CONTACTS_LAYOUT:n`` adds, per radar line, the contact it sees
(``EnvConfig.contacts``): n ship flags, n closing speeds, n crossing speeds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from marine_marl.errors import InputError

OBS_LAYOUT = "marine_marl.obs.v1"
CONTACTS_LAYOUT = OBS_LAYOUT + "+contacts"
N_OS_STATE = 5  # [commanded rudder, commanded speed, heading error, distance to goal, collision flag] (Eq. 16)
# The centralised critic's state (MAPPO): per other ship seen, [present, forward, starboard, relative velocity
# forward, starboard, cos and sin of her heading relative, her heading error, the encounter held with her (5 flags)]
CRITIC_SHIP_FEATURES = 13


def critic_state_dim(n_ships: int) -> int:
    """Width of the centralised critic's state seeing ``n_ships`` other ships: the episode's elapsed share, then
    ``CRITIC_SHIP_FEATURES`` per ship."""
    return 1 + CRITIC_SHIP_FEATURES * n_ships


def has_contacts(layout_name: str) -> bool:
    """Whether a layout id (``Layout.name``) is one with radar contacts."""
    return layout_name.startswith(CONTACTS_LAYOUT + ":")


def radar_dims(layout: str) -> int:
    """How many leading observation dimensions are radar lengths: n for the environment's layouts
    ``OBS_LAYOUT:n`` and ``CONTACTS_LAYOUT:n``, 0 for any other."""
    name, _, n = layout.rpartition(":")
    return int(n) if name in (OBS_LAYOUT, CONTACTS_LAYOUT) and n.isdigit() else 0


@dataclass(frozen=True)
class Layout:
    """What a network's inputs and outputs mean: the env's layout id, sizes and boxes."""

    name: str
    obs_dim: int
    act_dim: int
    obs_low: tuple[float, ...]
    obs_high: tuple[float, ...]
    act_low: tuple[float, ...]
    act_high: tuple[float, ...]

    @classmethod
    def of(cls, env) -> Layout:
        """The layout of anything with the VecEnv attributes (obs_dim, act_dim, the four bounds, layout)."""

        def floats(a):
            return tuple(float(x) for x in np.asarray(a, np.float64).reshape(-1))

        return cls(
            str(env.layout),
            int(env.obs_dim),
            int(env.act_dim),
            floats(env.obs_low),
            floats(env.obs_high),
            floats(env.act_low),
            floats(env.act_high),
        )


def check_layout(saved: Layout, env: Layout, file: str | None = None) -> None:
    """InputError naming the first way the checkpoint's layout differs from the environment's.

    The observation bounds may differ (the distance cap is the chart's diagonal, so it changes with the chart): the
    network normalises with the bounds it was trained with, which travel in its weights. The action box may not: the
    policy's actions are mapped into the box it was trained with.
    """

    def fail(problem, key):
        raise InputError(problem, file=file, key=f"layout.{key}")

    if saved.obs_dim != env.obs_dim:
        fail(
            f"checkpoint expects {saved.obs_dim} observations (layout {saved.name!r}), the environment gives "
            f"{env.obs_dim} (layout {env.name!r})",
            "obs_dim",
        )
    if saved.act_dim != env.act_dim:
        fail(
            f"checkpoint gives {saved.act_dim} actions (layout {saved.name!r}), the environment takes {env.act_dim} "
            f"(layout {env.name!r})",
            "act_dim",
        )
    if saved.name != env.name:
        fail(f"checkpoint was trained on layout {saved.name!r}, the environment's is {env.name!r}", "name")
    lo, hi, elo, ehi = (np.array(b) for b in (saved.act_low, saved.act_high, env.act_low, env.act_high))
    differ = ~(np.isclose(lo, elo, rtol=1e-6, atol=1e-9) & np.isclose(hi, ehi, rtol=1e-6, atol=1e-9))
    if differ.any():
        i = int(np.argmax(differ))
        fail(
            f"checkpoint's action {i} spans [{lo[i]:g}, {hi[i]:g}], the environment's [{elo[i]:g}, {ehi[i]:g}] "
            f"(layout {env.name!r})",
            "act_bounds",
        )
