"""Velocity obstacles (Fiorini & Shiller 1998) with the COLREGs side constraint of classical practice (Kuwata et al.
2014; the paper has no such baseline).

A TS's velocity obstacle is the set of own velocities that bring the pair within ``radius_nm`` (d_collision plus a
margin) within ``horizon_s``, both ships sailing straight: a truncated collision cone. The candidates are headings
around the present one times a few speeds; the ship takes the one nearest its preferred velocity (toward the goal at
the route speed) that lies outside every cone, keeps a free run of water ahead (radar lines) and, for a TS it must
keep out of the way of in a head-on or crossing give-way encounter, passes it on the COLREGs side: the relative
velocity to starboard of the line of sight, so the TS stays on the ship's port hand (prefer starboard manoeuvres).
The side is kept from the moment the duty arises (a collision risk in that encounter) until the TS is passed or
leaves the action area, so that the ship does not swing back across the TS's bow once the risk has eased.

Each broken condition costs a penalty instead of ruling the candidate out, so that when every velocity is inside
some cone the ship still takes the least bad one: land and cones weigh most, the COLREGs side less (Rule 2(b):
departing from the rules to avoid immediate danger).
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.controllers.autopilot import Autopilot, AutopilotConfig
from marine_marl.controllers.base import Controller, ShipView
from marine_marl.controllers.classical import (
    LandConfig,
    commands,
    heading_room,
    min_distance,
    others,
    velocity,
)
from marine_marl.controllers.scripted import LosConfig, los_heading
from marine_marl.sensing.encounter import Encounter
from marine_marl.units import wrap_pi

KEEP_TO_PORT = (Encounter.HEAD_ON, Encounter.CROSSING_GIVE_WAY)


class VoConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    radius_nm: float = Field(0.25, gt=0.0, description="Cone radius: d_collision 0.136 nm plus a margin, nm.")
    horizon_s: float = Field(
        300.0,
        gt=0.0,
        description="Truncation of the cones: closer approaches later than this are not obstacles yet, s.",
    )
    heading_span_deg: float = Field(
        120.0, gt=0.0, le=180.0, description="Candidate headings reach this far either side of the present one, deg."
    )
    heading_step_deg: float = Field(5.0, gt=0.0, description="Spacing of the candidate headings, deg.")
    speed_fractions: tuple[float, ...] = Field(
        (1.0, 0.75, 0.5, 0.25), description="Candidate speeds, fractions of the route speed."
    )
    land_run_nm: float = Field(
        0.5,
        gt=0.0,
        description="Free run a heading needs ahead, nm (never more than to the goal, plus the corridor's half-width).",
    )
    cone_penalty: float = Field(
        10.0,
        gt=0.0,
        description="Cost of a velocity inside a cone, plus that times its depth (radius - predicted miss) / radius.",
    )
    land_penalty: float = Field(10.0, gt=0.0, description="Cost of a heading short of free run.")
    colregs_penalty: float = Field(3.0, ge=0.0, description="Cost of passing a give-way TS on the wrong side.")
    colregs_cpa_nm: float = Field(
        1.0,
        gt=0.0,
        description="A give-way TS whose present DCPA is below this puts "
        "the side constraint on, nm (the encounter judgement's "
        "safe CPA).",
    )
    land: LandConfig = Field(default_factory=LandConfig, description="How land is read from the radar lines.")
    los: LosConfig = Field(
        LosConfig(lookahead_nm=100.0), description="Preferred heading; a lookahead past the goal aims straight at it."
    )


class Vo(Controller):
    """Velocity obstacles, the COLREGs side constraint and a land check; the autopilot steers the chosen heading."""

    name = "vo"

    def __init__(self, vessels, cfg: VoConfig = VoConfig(), autopilot: AutopilotConfig = AutopilotConfig()):
        self.cfg = cfg
        self.autopilot = Autopilot(vessels, autopilot)
        self.keep_to_port = None

    def reset(self, shape: tuple[int, int], envs: np.ndarray) -> None:
        if self.keep_to_port is None or self.keep_to_port.shape[:2] != shape:
            self.keep_to_port = np.zeros((*shape, shape[1]), bool)  # (B, N, N): TS j to be kept on the port hand
        self.keep_to_port[envs] = False

    def _candidates(self, view: ShipView, preferred: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Headings (B, N, H, 1), compass rad: the grid around the present heading, and the preferred heading
        itself; speeds (B, N, 1, S), kn."""
        cfg = self.cfg
        offsets = np.radians(np.arange(-cfg.heading_span_deg, cfg.heading_span_deg + 1e-9, cfg.heading_step_deg))
        heading = np.concatenate([view.heading[..., None] + offsets, preferred[..., None]], axis=-1)
        speed = view.hold_speed_kn[..., None] * np.asarray(cfg.speed_fractions)
        return heading[..., None], speed[..., None, :]

    def act(self, view: ShipView) -> np.ndarray:
        cfg, rep = self.cfg, view.encounters
        preferred = los_heading(view, cfg.los)
        heading, speed = self._candidates(view, preferred)
        v_pref = velocity(preferred, view.hold_speed_kn)[:, :, None, None, :]
        v_cand = velocity(heading, speed)  # (B, N, H, S, 2)
        scale = np.maximum(np.linalg.norm(v_pref, axis=-1), 1e-12)
        cost = np.linalg.norm(v_cand - v_pref, axis=-1) / scale

        # the cones, against every TS: (B, N, H, S, N)
        rel_pos = (view.pos[:, None, :, :] - view.pos[:, :, None, :])[:, :, None, None]  # TS j from ship i
        rel_vel = v_cand[..., None, :] - velocity(view.heading, view.speed_kn)[:, None, None, None]  # i from j
        miss = min_distance(rel_pos, -rel_vel, cfg.horizon_s)
        depth = np.where(others(view)[:, :, None, None], (cfg.radius_nm - miss) / cfg.radius_nm, -1.0)
        cost = cost + np.sum(np.where(depth > 0.0, cfg.cone_penalty * (1.0 + depth), 0.0), axis=-1)

        # the COLREGs side: relative velocity to starboard of the line of sight (cross product ≤ 0, x east y north)
        closing = others(view) & rep.in_action_area & (rep.tcpa_s > 0.0)
        duty = closing & np.isin(view.encounter, KEEP_TO_PORT) & (rep.dcpa_nm < cfg.colregs_cpa_nm)
        self.keep_to_port = (self.keep_to_port & closing) | duty
        cross = rel_pos[..., 0] * rel_vel[..., 1] - rel_pos[..., 1] * rel_vel[..., 0]
        wrong_side = self.keep_to_port[:, :, None, None] & (cross > 0.0)
        cost = cost + cfg.colregs_penalty * wrong_side.any(axis=-1)

        # land: the free run along each heading (whatever the speed)
        run, need = heading_room(view, cfg.land, heading[..., 0] - view.heading[..., None], cfg.land_run_nm)
        short = run < need
        cost = cost + cfg.land_penalty * short[..., None]

        best = np.argmin(cost.reshape(*cost.shape[:2], -1), axis=-1)
        h, s = np.unravel_index(best, cost.shape[2:])
        wanted = np.take_along_axis(heading[..., 0], h[..., None], axis=-1)[..., 0]
        rudder = self.autopilot.rudder_deg(view.heading, wrap_pi(wanted), view.speed_kn, view.max_rudder_deg, view.dt_s)
        return commands(rudder, np.take_along_axis(speed[..., 0, :], s[..., None], axis=-1)[..., 0])
