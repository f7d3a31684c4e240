"""Command shaping: what a learning ship's command becomes before the dynamics see it. §3.3.2's speed rule (the free
speed outside the action area, the speed authority inside it) and the transit autopilot of a policy-driven ship
(§2.2: the action area times collision avoidance). docs/model.md, "Speed inside the action area" and "Steering
outside the action area"."""

from __future__ import annotations

import numba
import numpy as np

from marine_marl.controllers.autopilot import Autopilot
from marine_marl.env.config import EnvConfig
from marine_marl.geo.segment_index import SegmentGrid
from marine_marl.sensing.encounter import Encounter, EncounterReport

DUTY_TO_ACT = np.zeros(max(Encounter) + 1, bool)  # by Encounter: the observer must act (Rules 13-15)
DUTY_TO_ACT[[Encounter.HEAD_ON, Encounter.OVERTAKING, Encounter.CROSSING_GIVE_WAY]] = True


def caller_command(
    command: np.ndarray, actions: np.ndarray, driven: np.ndarray, max_rudder_deg: np.ndarray, max_speed_kn: np.ndarray
) -> tuple[int, int] | None:
    """Writes the caller's actions (B, N, 2) [rudder deg, speed kn] of the ``driven`` ships into ``command`` in place,
    each clipped to its ship's box (Eq. 17); one compiled pass, since a step of a few ships is mostly plumbing. The
    (b, i) of the first driven ship whose action is not finite, ``command`` then untouched; else None."""
    bad = _caller_command(command, np.asarray(actions, np.float64), driven, max_rudder_deg, max_speed_kn)
    return None if bad < 0 else divmod(int(bad), driven.shape[1])


@numba.njit(cache=True)
def _caller_command(command, actions, driven, max_rudder, max_speed):
    B, N = driven.shape
    for b in range(B):
        for i in range(N):
            if driven[b, i] and not (np.isfinite(actions[b, i, 0]) and np.isfinite(actions[b, i, 1])):
                return b * N + i
    for b in range(B):
        for i in range(N):
            if driven[b, i]:
                command[b, i, 0] = min(max(actions[b, i, 0], -max_rudder[b, i]), max_rudder[b, i])
                command[b, i, 1] = min(max(actions[b, i, 1], 0.0), max_speed[b, i])
    return -1


def authorise_speed(
    command: np.ndarray,
    held: np.ndarray,
    report: EncounterReport,
    encounter: np.ndarray,
    cfg: EnvConfig,
    ships: np.ndarray,
) -> None:
    """Gives the learning ships of ``ships`` (B, N) the speed §3.3.2 authorises for the one they ask, in place in
    ``command`` (B, N, 2) [rudder deg, speed kn], the others keeping theirs: ``free_speed_kn`` while no TS is in
    its action area; with ``speed_authority`` "duty", also the speed it had (in ``held``, the commands in force)
    while the TSs in it set no duty to act (none head-on, overtaken or to give way to, none in its domain): Rule 17
    stands it on. With ``encounter_speed_max`` "free", no more than ``free_speed_kn`` unless a TS is in its
    domain."""
    if cfg.free_speed_kn is None:
        return
    _authorise(
        command,
        held,
        np.ascontiguousarray(ships, np.bool_),
        report.in_danger,
        report.n_in_action_area,
        np.ascontiguousarray(encounter),
        DUTY_TO_ACT,
        float(cfg.free_speed_kn),
        cfg.encounter_speed_max == "free",
        cfg.speed_authority == "duty",
    )


@numba.njit(cache=True)
def _authorise(command, held, ships, in_danger, n_in_action_area, encounter, duty_to_act, free_kn, cap_free, duty):
    for b in range(command.shape[0]):
        for i in range(command.shape[1]):
            if not ships[b, i]:
                continue
            if n_in_action_area[b, i] == 0:
                command[b, i, 1] = free_kn
            elif not in_danger[b, i]:
                v = command[b, i, 1]
                if cap_free:
                    v = min(v, free_kn)
                if duty:
                    stands_on = True  # no TS in the action area sets a duty to act
                    for j in range(encounter.shape[2]):
                        stands_on &= not duty_to_act[encounter[b, i, j]]
                    if stands_on:
                        v = held[b, i, 1]
                command[b, i, 1] = v


class TransitAutopilot:
    """Steers the policy-driven ships in transit (``EnvConfig.transit_autopilot``), and with
    ``EnvConfig.transit_autopilot_learning`` the caller-driven ones, for the point each steers for: no
    TS in the action area, which times collision avoidance (§2.2), and that point in sight, so that no land needs
    avoiding on the way. Its autopilot is built on first use: the yaw gain runs a turning trial."""

    def __init__(self, vessels: np.ndarray, grid: SegmentGrid, chart_id: np.ndarray, sight_clearance_nm: float):
        self.vessels, self.grid, self.chart_id, self.clearance = vessels, grid, chart_id, sight_clearance_nm
        self._autopilot = None

    def in_transit(
        self, ships: np.ndarray, n_in_action_area: np.ndarray, pos: np.ndarray, target: np.ndarray
    ) -> np.ndarray:
        """(B, N): those of ``ships`` in transit."""
        free = ships & (n_in_action_area == 0)
        if not free.any():
            return free
        return free & self.grid.in_sight(self.chart_id, pos, target, free, self.clearance)

    def rudder_deg(
        self, heading: np.ndarray, heading_error: np.ndarray, sog_kn: np.ndarray, max_rudder_deg: np.ndarray, dt_s
    ) -> np.ndarray:
        """(B, N) deg: the autopilot's rudder toward the point each ship steers for."""
        return self.autopilot.rudder_deg(heading, heading + heading_error, sog_kn, max_rudder_deg, dt_s)

    @property
    def autopilot(self) -> Autopilot:
        if self._autopilot is None:
            self._autopilot = Autopilot(self.vessels)
        return self._autopilot
