"""Scripted ship behaviours: constant (the paper's TS), waypoints (line-of-sight guidance) and colregs (rule-based)."""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.controllers.autopilot import Autopilot, AutopilotConfig
from marine_marl.controllers.base import Controller, ShipView, bearing_to
from marine_marl.sensing.encounter import Encounter
from marine_marl.units import wrap_pi


def _commands(rudder_deg, speed_kn) -> np.ndarray:
    return np.stack([rudder_deg, speed_kn], axis=-1)


class Constant(Controller):
    """Hold the scenario's course and speed: the TS "unable to manipulate the rudder" of §4.3.1. The autopilot only
    keeps the heading against wind and waves."""

    name = "constant"

    def __init__(self, vessels, cfg: AutopilotConfig = AutopilotConfig()):
        self.autopilot = Autopilot(vessels, cfg)

    def act(self, view: ShipView) -> np.ndarray:
        rudder = self.autopilot.rudder_deg(
            view.heading, view.hold_heading, view.speed_kn, view.max_rudder_deg, view.dt_s
        )
        return _commands(rudder, view.hold_speed_kn)


class LosConfig(BaseModel):
    """Line-of-sight guidance along the route's legs."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    lookahead_nm: float = Field(0.3, gt=0.0, description="Line-of-sight lookahead distance along the leg, nm.")


def los_heading(view: ShipView, cfg: LosConfig) -> np.ndarray:
    """Line-of-sight guidance (Fossen 2021, §12.3): steer for the point ``lookahead_nm`` down the leg from the ship's
    projection on it, so the ship converges on the leg instead of cutting corners."""
    leg = view.target - view.leg_start
    length = np.linalg.norm(leg, axis=-1, keepdims=True)
    along = leg / np.maximum(length, 1e-12)
    s = np.sum((view.pos - view.leg_start) * along, axis=-1, keepdims=True)
    aim = view.leg_start + along * np.clip(s + cfg.lookahead_nm, 0.0, length)
    close = np.linalg.norm(view.target - view.pos, axis=-1) < cfg.lookahead_nm
    return np.where(close, bearing_to(view.pos, view.target), bearing_to(view.pos, aim))


class Waypoints(Controller):
    """Follow the route (waypoints, then the goal) by line-of-sight guidance at the scenario's speed."""

    name = "waypoints"

    def __init__(self, vessels, cfg: LosConfig = LosConfig(), autopilot: AutopilotConfig = AutopilotConfig()):
        self.cfg = cfg
        self.autopilot = Autopilot(vessels, autopilot)

    def act(self, view: ShipView) -> np.ndarray:
        wanted = los_heading(view, self.cfg)
        rudder = self.autopilot.rudder_deg(view.heading, wanted, view.speed_kn, view.max_rudder_deg, view.dt_s)
        return _commands(rudder, view.hold_speed_kn)


class ColregsConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    safe_cpa_nm: float = Field(
        1.0,
        gt=0.0,
        description="A predicted CPA below this is a risk of collision, nm (the encounter judgement's safe CPA).",
    )
    give_way_alteration_deg: float = Field(
        40.0,
        gt=0.0,
        lt=90.0,
        description="Course off the route to starboard while giving way, deg (≥ 30: readily apparent, Rule 8(b)).",
    )
    danger_alteration_deg: float = Field(
        90.0, gt=0.0, le=180.0, description="Under immediate danger: steer this far to starboard of the TS's bearing."
    )
    land_clearance_nm: float = Field(
        0.4, gt=0.0, description="A heading whose radar line reads less than this is blocked."
    )
    blocked_speed_factor: float = Field(
        0.5,
        gt=0.0,
        le=1.0,
        description="Speed factor when the wanted alteration is blocked (Rule 8(e): slacken speed).",
    )


GIVE_WAY = (Encounter.HEAD_ON, Encounter.CROSSING_GIVE_WAY, Encounter.OVERTAKING)


class Colregs(Controller):
    """A rule-abiding ship. Follows its route; when a TS in the action area is on a collision course (CPA below
    ``safe_cpa_nm``, not yet passed) and this ship must keep out of the way (head-on, crossing give-way, overtaking,
    Rules 13-15), it holds a course ``give_way_alteration_deg`` to starboard of its route until the risk is gone.
    As stand-on ship (Rule 17) it holds course and speed, until the TS is inside its domain: then (Rule 17(b), Rule
    2) it steers to starboard, away from the TS. Headings whose radar line is shorter than ``land_clearance_nm`` are
    given up step by step toward the route, and the ship slows when it cannot alter enough."""

    name = "colregs"

    def __init__(
        self,
        vessels,
        cfg: ColregsConfig = ColregsConfig(),
        los: LosConfig = LosConfig(),
        autopilot: AutopilotConfig = AutopilotConfig(),
    ):
        self.cfg, self.los = cfg, los
        self.autopilot = Autopilot(vessels, autopilot)
        self.giving_way = self.give_way_course = self.stand_on_course = self.standing_on = None

    def reset(self, shape: tuple[int, int], envs: np.ndarray) -> None:
        if self.giving_way is None or self.giving_way.shape[:2] != shape:
            self.giving_way = np.zeros((*shape, shape[1]), bool)  # (B, N, N): keeping out of the way of TS j
            self.give_way_course = np.zeros(shape)  # (B, N): the altered course held meanwhile
            self.standing_on = np.zeros(shape, bool)
            self.stand_on_course = np.zeros(shape)  # (B, N): the course held as stand-on ship
        self.giving_way[envs] = False
        self.standing_on[envs] = False

    def act(self, view: ShipView) -> np.ndarray:
        cfg, rep = self.cfg, view.encounters
        route = los_heading(view, self.los)
        closing = rep.in_action_area & (rep.tcpa_s > 0.0) & view.active[:, None, :]
        risk = closing & (rep.dcpa_nm < cfg.safe_cpa_nm)
        was_giving_way = self.giving_way.any(axis=-1)
        self.giving_way = (self.giving_way & closing) | (risk & np.isin(view.encounter, GIVE_WAY))
        give_way = self.giving_way.any(axis=-1)
        starts = give_way & ~was_giving_way
        self.give_way_course = np.where(
            starts, view.heading + np.radians(cfg.give_way_alteration_deg), self.give_way_course
        )
        stand_on = (risk & np.isin(view.encounter, (Encounter.CROSSING_STAND_ON, Encounter.BEING_OVERTAKEN))).any(
            axis=-1
        ) & ~give_way
        self.stand_on_course = np.where(stand_on & ~self.standing_on, view.heading, self.stand_on_course)
        self.standing_on = stand_on
        danger_pair = rep.immediate_danger & view.active[:, None, :]
        danger = danger_pair.any(axis=-1)
        # the nearest TS inside the domain sets the escape heading
        nearest = np.argmin(np.where(danger_pair, rep.range_nm, np.inf), axis=-1)
        bearing_ts = view.heading + np.take_along_axis(rep.rel_bearing, nearest[..., None], axis=-1)[..., 0]

        wanted = np.where(give_way, self.give_way_course, route)
        wanted = np.where(stand_on, self.stand_on_course, wanted)
        wanted = np.where(danger, bearing_ts + np.radians(cfg.danger_alteration_deg), wanted)
        wanted, blocked = self._clear_of_land(view, wanted, route)

        rudder = self.autopilot.rudder_deg(view.heading, wanted, view.speed_kn, view.max_rudder_deg, view.dt_s)
        speed = np.where(
            blocked & (give_way | danger), view.hold_speed_kn * cfg.blocked_speed_factor, view.hold_speed_kn
        )
        return _commands(rudder, speed)

    def _clear_of_land(self, view: ShipView, wanted, route):
        """Walk the wanted heading back toward the route, one radar line at a time, until its line is clear."""
        n = view.radar_nm.shape[-1]
        spacing = 2.0 * np.pi / n
        offset = wrap_pi(wanted - route)
        steps = np.ceil(np.abs(offset) / spacing).astype(int)
        out = route.copy()
        found = np.zeros(wanted.shape, bool)
        for k in range(int(steps.max(initial=0)) + 1):  # at most n/2 radar lines, not ships
            cand = route + np.sign(offset) * np.maximum(np.abs(offset) - k * spacing, 0.0)
            line = np.rint(wrap_pi(cand - view.heading) / spacing).astype(int) % n
            clear = np.take_along_axis(view.radar_nm, line[..., None], axis=-1)[..., 0] >= self.cfg.land_clearance_nm
            take = clear & ~found & (k <= steps)
            out = np.where(take, cand, out)
            found |= take
        return out, ~found | (np.abs(wrap_pi(out - wanted)) > 1e-9)
