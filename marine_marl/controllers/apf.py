"""Artificial potential field (Khatib 1986; for ships, Naeem, Irwin & Yang 2012): the goal attracts, land and TSs
repel, and the sum of the forces is the heading the autopilot steers for.

- Goal: a unit pull toward the goal (a conical potential: the same at any distance, so that far repulsion is weighed
  against a fixed pull).
- Land: each radar line that reads land within ``land_range_nm`` pushes the ship away from that point with Khatib's
  FIRAS magnitude, η (1/ρ - 1/ρ₀) / ρ².
- TSs, aware of their motion: a TS that will pass closer than ``ts_cpa_nm`` (DCPA) in the future (TCPA > 0) pushes the
  ship along the miss vector (from the TS to the ship at the closest point of approach), harder as the DCPA falls and
  the CPA comes nearer in time; with no miss vector to follow (a collision course) the push goes to starboard. Close
  up, a TS also repels from its present position as land does.

The speed falls as the force turns away from the goal direction: a ship pushed sideways slows down.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.controllers.autopilot import Autopilot, AutopilotConfig
from marine_marl.controllers.base import Controller, ShipView, bearing_to
from marine_marl.controllers.classical import LandConfig, commands, land_lines, line_bearings, others, velocity


class ApfConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    goal_gain: float = Field(1.0, gt=0.0, description="Magnitude of the goal's pull.")
    land_gain: float = Field(0.002, ge=0.0, description="η of land, per radar line, nm³.")
    land_range_nm: float = Field(0.6, gt=0.0, description="ρ₀ of land: farther readings do not repel, nm.")
    ts_gain: float = Field(2.0, ge=0.0, description="Largest push of one TS on a collision course.")
    ts_cpa_nm: float = Field(0.8, gt=0.0, description="A TS predicted to pass farther than this does not push, nm.")
    ts_tcpa_s: float = Field(300.0, gt=0.0, description="Time scale of the push: it falls as exp(-TCPA / this).")
    starboard_nm: float = Field(
        0.1,
        ge=0.0,
        description="Miss distances below about this push to starboard rather than along the miss vector, nm.",
    )
    ts_near_gain: float = Field(0.005, ge=0.0, description="η of a TS's present position, nm³.")
    ts_near_nm: float = Field(0.4, gt=0.0, description="ρ₀ of a TS's present position, nm.")
    min_speed_frac: float = Field(
        0.3,
        gt=0.0,
        le=1.0,
        description="Least speed, fraction of the route speed, when the force points away from the goal.",
    )
    land: LandConfig = Field(default_factory=LandConfig, description="How land is read from the radar lines.")


def firas(distance: np.ndarray, gain: float, reach: float) -> np.ndarray:
    """Khatib's repulsion magnitude η (1/ρ - 1/ρ₀) / ρ² inside ρ₀, zero outside."""
    d = np.maximum(distance, 1e-6)
    return np.where(d < reach, gain * (1.0 / d - 1.0 / reach) / d**2, 0.0)


class Apf(Controller):
    """Steer along the sum of the goal's pull and the pushes of land and TSs."""

    name = "apf"

    def __init__(self, vessels, cfg: ApfConfig = ApfConfig(), autopilot: AutopilotConfig = AutopilotConfig()):
        self.cfg = cfg
        self.autopilot = Autopilot(vessels, autopilot)

    def act(self, view: ShipView) -> np.ndarray:
        cfg = self.cfg
        goal_dir = bearing_to(view.pos, view.target)
        force = cfg.goal_gain * np.stack([np.sin(goal_dir), np.cos(goal_dir)], axis=-1)
        force = force + self._land(view) + self._ships(view)
        wanted = np.arctan2(force[..., 0], force[..., 1])
        rudder = self.autopilot.rudder_deg(view.heading, wanted, view.speed_kn, view.max_rudder_deg, view.dt_s)
        along_goal = np.cos(wanted - goal_dir)
        speed = view.hold_speed_kn * np.clip(along_goal, cfg.min_speed_frac, 1.0)
        return commands(rudder, speed)

    def _land(self, view: ShipView) -> np.ndarray:
        """(B, N, 2): the push of every land reading, away from it."""
        land = land_lines(view, self.cfg.land)
        bearing = view.heading[..., None] + line_bearings(view)  # compass bearing of each line
        push = firas(land, self.cfg.land_gain, self.cfg.land_range_nm)  # echo lines read infinity: no push
        away = -np.stack([np.sin(bearing), np.cos(bearing)], axis=-1)
        return np.sum(push[..., None] * away, axis=-2)

    def _ships(self, view: ShipView) -> np.ndarray:
        """(B, N, 2): the pushes of the TSs, from their predicted closest approach and their present position."""
        cfg, rep = self.cfg, view.encounters
        vel = velocity(view.heading, view.speed_kn)  # nm/s
        rel_pos = view.pos[:, None, :, :] - view.pos[:, :, None, :]  # TS j from ship i, (B, N, N, 2)
        rel_vel = vel[:, None, :, :] - vel[:, :, None, :]
        tcpa = np.maximum(rep.tcpa_s, 0.0)[..., None]
        miss = -(rel_pos + rel_vel * tcpa)  # ship i from TS j at the CPA
        starboard = np.stack([np.cos(view.heading), -np.sin(view.heading)], axis=-1)[:, :, None, :]
        direction = miss + cfg.starboard_nm * starboard
        direction = direction / np.maximum(np.linalg.norm(direction, axis=-1, keepdims=True), 1e-12)
        threat = np.clip(1.0 - rep.dcpa_nm / cfg.ts_cpa_nm, 0.0, 1.0) * np.exp(-rep.tcpa_s / cfg.ts_tcpa_s)
        threat = np.where(others(view) & (rep.tcpa_s > 0.0), cfg.ts_gain * threat, 0.0)
        near = np.where(others(view), firas(rep.range_nm, cfg.ts_near_gain, cfg.ts_near_nm), 0.0)
        away = -rel_pos / np.maximum(rep.range_nm[..., None], 1e-12)
        return np.sum(threat[..., None] * direction + near[..., None] * away, axis=-2)
