"""Dynamic window approach (Fox, Burgard & Thrun 1997), adapted to a ship: the window is the rudder and speed commands
the ship can act on within one decision step; each is forward-simulated over a short horizon, checked against land
(radar lines) and the TSs' straight-line motion, and scored on goal heading, clearance and speed.

The turn model is kinematic, r = K(U) δ, with the autopilot's yaw gain measured on the vessel model: the usv7m's yaw
rate settles within a second of a rudder change, so holding a rudder for the 5 s step is a circular arc, and the ship
then holds the heading it reached (the autopilot steadies it). Simulating the full dynamics would need state the
controller does not see (sway, the rudder's position, the speed loop) and would cost a dynamics run per candidate per
step; the kinematic model is closed-form and batched over every candidate at once.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.controllers.autopilot import Autopilot, AutopilotConfig
from marine_marl.controllers.base import Controller, ShipView
from marine_marl.controllers.classical import (
    S_PER_H,
    LandConfig,
    commands,
    heading_room,
    min_distance,
    others,
    velocity,
)
from marine_marl.controllers.scripted import LosConfig, los_heading
from marine_marl.units import wrap_pi


class DwaConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    n_rudder: int = Field(
        11,
        ge=3,
        description="Rudder angles in the window, evenly from full port to full "
        "starboard (the 20°/s servo reaches any of them within the step).",
    )
    speed_step_kn: float = Field(
        4.0,
        gt=0.0,
        description="Speed change reachable in one step, kn (the speed loop takes 14 kn to 10 kn or 16 kn in 5 s).",
    )
    min_speed_kn: float = Field(2.0, ge=0.0, description="Slowest speed in the window, kn.")
    horizon_s: float = Field(120.0, gt=0.0, description="How far ahead each candidate is simulated against TSs, s.")
    ship_clearance_nm: float = Field(
        0.25,
        gt=0.0,
        description="A candidate passing a TS closer than this is inadmissible, nm: d_collision 0.136 plus a margin.",
    )
    land_run_nm: float = Field(
        0.5,
        gt=0.0,
        description="Free run a heading needs ahead, nm (never more than to "
        "the goal, plus the corridor's half-width): a ship keeps "
        "room to turn instead of creeping up to land slowly.",
    )
    clearance_cap_nm: float = Field(1.0, gt=0.0, description="Clearance above this scores no better, nm.")
    heading_weight: float = Field(1.0, ge=0.0, description="Weight of the goal heading term (Fox et al.'s α).")
    clearance_weight: float = Field(0.3, ge=0.0, description="Weight of the clearance term (β).")
    speed_weight: float = Field(0.2, ge=0.0, description="Weight of the speed term (γ).")
    starboard_weight: float = Field(
        0.02,
        ge=0.0,
        description="Weight of a small preference for starboard "
        "rudder, so that a symmetric encounter (head-on) is "
        "resolved to starboard, as COLREGs would.",
    )
    goal_lambda: float = Field(
        0.8,
        gt=0.0,
        le=1.0,
        description="The window also holds the rudder that removes "
        "this fraction of the goal heading error in one "
        "step, so open water needs no grid-sized zigzag.",
    )
    land: LandConfig = Field(default_factory=LandConfig, description="How land is read from the radar lines.")
    los: LosConfig = Field(
        LosConfig(lookahead_nm=100.0), description="Goal heading; a lookahead past the goal aims straight at it."
    )


class Dwa(Controller):
    """Each step: the admissible command of the window with the best objective, or, when none is admissible, the one
    with the most clearance."""

    name = "dwa"

    def __init__(self, vessels, cfg: DwaConfig = DwaConfig(), autopilot: AutopilotConfig = AutopilotConfig()):
        self.cfg = cfg
        self.autopilot = Autopilot(vessels, autopilot)
        self.goal_pilot = Autopilot(vessels, autopilot.model_copy(update={"lambda_": cfg.goal_lambda}))

    def _window(self, view: ShipView, goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Candidate commands, each (B, N, C): rudder deg and speed kn."""
        cfg = self.cfg
        grid = np.linspace(1.0, -1.0, cfg.n_rudder)[None, None, :] * view.max_rudder_deg[..., None]
        to_goal = self.goal_pilot.rudder_deg(view.heading, goal, view.speed_kn, view.max_rudder_deg, view.dt_s)
        rudder = np.concatenate([grid, to_goal[..., None]], axis=-1)
        u, step = view.speed_kn[..., None], cfg.speed_step_kn
        wanted = np.clip(view.hold_speed_kn[..., None], u - step, u + step)
        speed = np.concatenate([u + step, u, u - step, wanted], axis=-1)
        speed = np.clip(speed, cfg.min_speed_kn, view.max_speed_kn[..., None])
        n_r, n_s = rudder.shape[-1], speed.shape[-1]
        return (np.repeat(rudder, n_s, axis=-1), np.tile(speed, (1, 1, n_r)))

    def act(self, view: ShipView) -> np.ndarray:
        cfg, dt = self.cfg, view.dt_s
        goal = los_heading(view, cfg.los)
        rudder, speed = self._window(view, goal)

        # first step: an arc at r = K(U) δ at the mean of the present and the commanded speed; then straight on
        u_arc = 0.5 * (view.speed_kn[..., None] + speed)
        k = self.autopilot.k_per_kn[..., None] * np.maximum(u_arc, self.autopilot.cfg.min_speed_kn)
        turn = k * np.radians(rudder) * dt
        heading = view.heading[..., None] + turn
        chord = np.sinc(turn / (2.0 * np.pi)) * u_arc * dt / S_PER_H  # nm; sinc(x) = sin(πx)/(πx)
        mid = view.heading[..., None] + 0.5 * turn
        p1 = view.pos[:, :, None, :] + np.stack([np.sin(mid), np.cos(mid)], axis=-1) * chord[..., None]

        # against the TSs, moving straight: from the arc's end over the rest of the horizon (B, N, C, N)
        ts_pos = view.pos + velocity(view.heading, view.speed_kn) * dt  # where the TSs are after the step
        rel_pos = ts_pos[:, None, None, :, :] - p1[:, :, :, None, :]
        rel_vel = (
            velocity(view.heading, view.speed_kn)[:, None, None, :, :] - velocity(heading, speed)[:, :, :, None, :]
        )
        d_ts = min_distance(rel_pos, rel_vel, cfg.horizon_s - dt)
        d_ts = np.minimum(d_ts, view.encounters.range_nm[:, :, None, :])
        d_ts = np.where(others(view)[:, :, None, :], d_ts, np.inf).min(axis=-1)

        # against land: the free run along the new heading, seen from here (the arc is at most ~40 m long)
        run, need = heading_room(view, cfg.land, heading - view.heading[..., None], cfg.land_run_nm)

        admissible = (d_ts >= cfg.ship_clearance_nm) & (run >= need)
        clearance = np.minimum(np.minimum(d_ts, run), cfg.clearance_cap_nm)
        score = (
            cfg.heading_weight * (1.0 - np.abs(wrap_pi(heading - goal[..., None])) / np.pi)
            + cfg.clearance_weight * clearance / cfg.clearance_cap_nm
            + cfg.speed_weight
            * (1.0 - np.abs(speed - view.hold_speed_kn[..., None]) / np.maximum(view.hold_speed_kn[..., None], 1e-9))
            + cfg.starboard_weight * rudder / view.max_rudder_deg[..., None]
        )
        any_ok = admissible.any(axis=-1, keepdims=True)
        # with no admissible command the ship takes the one that keeps it farthest from everything
        best = np.argmax(np.where(any_ok, np.where(admissible, score, -np.inf), clearance), axis=-1)[..., None]
        return commands(
            np.take_along_axis(rudder, best, axis=-1)[..., 0], np.take_along_axis(speed, best, axis=-1)[..., 0]
        )
