"""The scenario protocol of the training waters (§4.2): what the World asks its hooks at episode events
(``marine_marl.env.events`` does what they answer). Without hooks a World plays its scenarios as written.

A hook may read the World's public state: ``pos`` (B, N, 2) nm, ``heading`` (B, N) rad, ``vel_kn`` (B, N, 2),
``active`` (B, N), ``own`` (B,) the own ship's index, ``d_goal`` (B, N) nm, ``rng`` (B,) the envs' random streams
(draw from ``rng[b]`` only, so that every env keeps its own stream). It never writes to the World.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from marine_marl.env.world import World
    from marine_marl.scenario import Ship


@dataclass(frozen=True)
class WorldHooks:
    """Each hook is optional; None keeps the scenario's behaviour.

    ``goal_sampler(b, i, pos_nm, rng) -> (x, y)``: arrival draws a new goal instead of ending the ship: it collects
    the goal reward and sails on for the goal drawn for it.
    ``ts_placer(b, i, world) -> (start, goal, speed_kn) | None``: the TSs are traffic that comes and goes. Every TS
    starts offstage (inactive); each step, each offstage TS of an env whose own ship sails asks for a track and enters
    on it (None: it stays offstage); a TS leaves once its encounter with the own ship is over (past the CPA and
    outside the own ship's action area), at or past its goal, or when it ends (land, another TS).
    ``ship_placer(b, world) -> list[Ship] | None``: env b's ships are placed afresh at every start of an episode:
    start, heading, speed, goal and route of each of its ships, in their order (their vessels and controllers stay
    the scenario's); None keeps the placement it had.
    """

    goal_sampler: Callable[[int, int, np.ndarray, np.random.Generator], Sequence[float]] | None = None
    ts_placer: Callable[[int, int, World], tuple | None] | None = None
    ship_placer: Callable[[int, World], Sequence[Ship] | None] | None = None
