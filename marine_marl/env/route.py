"""Route following: each ship steers for a route point (its waypoints, then its goal); a point within the acceptance
circle is passed, and a ship with ``waypoints_in_sight`` steers at once for the farthest point in sight
(docs/model.md, "Waypoints and the voyage plan"). And the goal geometry that the observation (Eq. 16) and the
rewards (Eq. 19-20) read. Arrays (B, N, ...); a route (B, N, K, 2) nm is padded with its goal."""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from marine_marl.geo.segment_index import SegmentGrid
from marine_marl.units import wrap_pi


def target_of(route: np.ndarray, route_idx: np.ndarray) -> np.ndarray:
    """(B, N, 2) nm: the route point each ship steers for."""
    return np.take_along_axis(route, route_idx[..., None, None], axis=2)[:, :, 0]


def advance(
    pos: np.ndarray,
    route: np.ndarray,
    route_idx: np.ndarray,
    route_len: np.ndarray,
    leg_start: np.ndarray,
    in_sight: np.ndarray,
    active: np.ndarray,
    grid: SegmentGrid,
    chart_id: np.ndarray,
    acceptance_nm: float,
    sight_clearance_nm: float,
) -> tuple[np.ndarray, np.ndarray]:
    """(route_idx, leg_start) after the ships at ``pos`` pass the route points within ``acceptance_nm`` and, those
    with ``in_sight``, skip to the farthest point in sight."""
    target = target_of(route, route_idx)
    passed = (np.hypot(target[..., 0] - pos[..., 0], target[..., 1] - pos[..., 1]) < acceptance_nm) & (
        route_idx < route_len - 1
    )
    leg_start = np.where(passed[..., None], target, leg_start)
    route_idx = route_idx + passed
    if in_sight.any():  # a later route point in sight is steered for at once
        ahead = grid.farthest_in_sight(
            chart_id, pos, route, route_idx, route_len, active & in_sight, sight_clearance_nm
        )
        leg_start = np.where((ahead > route_idx)[..., None], pos, leg_start)
        route_idx = ahead
    return route_idx, leg_start


@dataclass(eq=False)
class GoalGeometry:
    """Each ship's distance to its goal (nm, the ending's), to the route point it steers for (nm, the
    observation's) and heading error ψ_e to that point (Eq. 16, rad: its bearing minus the heading, + when it is to
    starboard), and the distance to go (nm, on to that point and along the rest of the route), Eq. 19-20's; each
    (B, N). Without waypoints the route point is the goal and the three distances are one."""

    d_goal: np.ndarray
    d_target: np.ndarray
    d_to_go: np.ndarray
    heading_error: np.ndarray

    @classmethod
    def of(
        cls, pos: np.ndarray, heading: np.ndarray, goal: np.ndarray, route: np.ndarray, route_idx: np.ndarray
    ) -> GoalGeometry:
        out = np.empty((4, *heading.shape))
        _goal_kernel(
            np.ascontiguousarray(pos, np.float64),
            np.ascontiguousarray(heading, np.float64),
            np.ascontiguousarray(goal, np.float64),
            np.ascontiguousarray(route, np.float64),
            np.ascontiguousarray(route_idx, np.int64),
            out,
        )
        return cls(*out)


@numba.njit(cache=True)
def _goal_kernel(pos, heading, goal, route, route_idx, out):
    for b in range(pos.shape[0]):
        goal_env(b, pos, heading, goal, route, route_idx, out)


@numba.njit(cache=True)
def goal_env(b, pos, heading, goal, route, route_idx, out):
    """out[0..3, b] = d_goal, d_target, d_to_go, heading_error of env ``b``'s ships; without waypoints (K = 1) the
    route point is the goal (a compiled pass calls it per env)."""
    K = route.shape[2]
    for i in range(pos.shape[1]):
        px, py = pos[b, i, 0], pos[b, i, 1]
        dx, dy = goal[b, i, 0] - px, goal[b, i, 1] - py
        d_goal = d_target = d_to_go = np.hypot(dx, dy)
        if K > 1:  # a waypoint stands in for the goal until it is passed
            k = route_idx[b, i]
            dx, dy = route[b, i, k, 0] - px, route[b, i, k, 1] - py
            d_target = np.hypot(dx, dy)
            beyond = 0.0  # the route's length from point k to the goal, summed from the goal back
            for j in range(K - 2, k - 1, -1):
                beyond += np.hypot(route[b, i, j + 1, 0] - route[b, i, j, 0], route[b, i, j + 1, 1] - route[b, i, j, 1])
            d_to_go = d_target + beyond
        out[0, b, i], out[1, b, i], out[2, b, i] = d_goal, d_target, d_to_go
        out[3, b, i] = _wrap_pi(np.arctan2(dx, dy) - heading[b, i])


_wrap_pi = numba.njit(cache=True)(wrap_pi)
