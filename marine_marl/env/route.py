"""Route following: each ship steers for a route point (its waypoints, then its goal); a point within the acceptance
circle is passed, and a ship with ``waypoints_in_sight`` steers at once for the farthest point in sight
(docs/model.md, "Waypoints and the voyage plan"). And the goal geometry that the observation (Eq. 16) and the
rewards (Eq. 19-20) read. Arrays (B, N, ...); a route (B, N, K, 2) nm is padded with its goal."""

from __future__ import annotations

from dataclasses import dataclass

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
        dx, dy = goal[..., 0] - pos[..., 0], goal[..., 1] - pos[..., 1]
        d_goal = d_target = d_to_go = np.hypot(dx, dy)
        if route.shape[2] > 1:  # a waypoint stands in for the goal until it is passed
            target = target_of(route, route_idx)
            dx, dy = target[..., 0] - pos[..., 0], target[..., 1] - pos[..., 1]
            d_target = np.hypot(dx, dy)
            legs = np.hypot(*np.moveaxis(np.diff(route, axis=2), -1, 0))  # (B, N, K - 1)
            beyond = np.cumsum(legs[..., ::-1], axis=-1)[..., ::-1]  # route length from point j to the goal
            beyond = np.concatenate([beyond, np.zeros_like(beyond[..., :1])], axis=-1)
            d_to_go = d_target + np.take_along_axis(beyond, route_idx[..., None], -1)[..., 0]
        return cls(d_goal, d_target, d_to_go, wrap_pi(np.arctan2(dx, dy) - heading))
