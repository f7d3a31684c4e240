"""What a controller sees and returns. The environment fills a ShipView each step; controllers never touch its
internals.

Every array has the batch first, (n_envs, n_ships, ...). A controller computes commands for all ships at once and
the environment keeps the rows of the ships it drives, so one code path serves one environment and a thousand.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from marine_marl.sensing.encounter import EncounterReport


@dataclass(eq=False)
class ShipView:
    """The ships as the sensing module saw them after the last step (nm, kn, compass rad)."""

    dt_s: float
    pos: np.ndarray  # (B, N, 2) nm, x east, y north
    heading: np.ndarray  # (B, N) compass rad
    yaw_rate: np.ndarray  # (B, N) rad/s, + to starboard
    speed_kn: np.ndarray  # (B, N) surge speed through the water, kn
    target: np.ndarray  # (B, N, 2) nm: the route point being steered for (a waypoint, then the goal)
    leg_start: np.ndarray  # (B, N, 2) nm: where the present leg of the route began
    hold_heading: np.ndarray  # (B, N) compass rad: the scenario's initial heading
    hold_speed_kn: np.ndarray  # (B, N) the scenario's speed
    max_rudder_deg: np.ndarray  # (B, N)
    max_speed_kn: np.ndarray  # (B, N)
    active: np.ndarray  # (B, N) bool
    radar_nm: np.ndarray  # (B, N, n_lines) radar line lengths, line i at i * 360/n deg from the bow
    encounters: EncounterReport  # pair [b, observer, target]
    encounter: np.ndarray  # (B, N, N) int8 Encounter held since the TS entered the action area
    observation: np.ndarray | None = None  # (B, N, n_lines + 5) what an agent sees (Eq. 14); for learned policies


class Controller:
    """A ship behaviour: ``act`` returns (B, N, 2) commands [rudder deg (+ starboard), speed kn]."""

    name = "controller"
    learned = False  # a trained policy: §3.3.2's speed rule and the transit autopilot apply to its commands
    contacts = False  # it reads the radar contacts in ShipView.observation

    def reset(self, shape: tuple[int, int], envs: np.ndarray) -> None:
        """Forget what was carried for the environments selected by ``envs`` (B,); stateless controllers need
        nothing."""

    def act(self, view: ShipView) -> np.ndarray:
        raise NotImplementedError


def bearing_to(pos: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Compass bearing (rad) from each pos (..., 2) to point (..., 2)."""
    d = point - pos
    return np.arctan2(d[..., 0], d[..., 1])
