"""The sense pass: what every ship senses after the dynamics, in one compiled call per step.

Position and velocity over ground (``vessel.dynamics``), the radar lines (``sensing.radar``), the ship domain on them
(``sensing.ship_domain``), the nearest land (``geo.segment_index``), the course judged (``sensing.course``), the
encounters (``sensing.encounter``) and, without waypoints, the goal geometry (``env.route``): each module's kernel for
one env, called env by env in one compiled loop, spread over numba's threads in large batches. The numbers are those
of each module's own function called in turn (tests/test_env.py). In a batch of one, sensing had been mostly the
plumbing around those seven calls (docs/experiments.md, "Throughput of the env and of training").

The pass carries a hash of those modules' sources (``compiled``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numba
import numpy as np

from marine_marl.env import route
from marine_marl.env.compiled import sources_hash
from marine_marl.env.route import goal_env
from marine_marl.geo import segment_index
from marine_marl.geo.segment_index import chart_ids, nearest_env
from marine_marl.sensing import course, encounter, radar, ship_domain
from marine_marl.sensing.course import log_and_mean_env
from marine_marl.sensing.encounter import encounter_args, encounter_constants, encounter_env
from marine_marl.sensing.radar import line_constants, radar_env
from marine_marl.sensing.ship_domain import domain_lines_of
from marine_marl.vessel import dynamics
from marine_marl.vessel.dynamics import sensed_env

if TYPE_CHECKING:
    from marine_marl.env.world import World


class Sensing:
    """The sense pass of one World: its fixed arguments made once, the pass run by calling it each step."""

    def __init__(self, w: World):
        cfg, rc = w.cfg, w.cfg.radar
        sin_rel, cos_rel, sin_min_half = line_constants(rc.n_lines, rc.min_half_angle)
        self._radar = (sin_rel, cos_rel, rc.range_nm, rc.ship_radius_nm, sin_min_half)
        self._reach = max(2.0 * w.d_collision_nm, cfg.rewards.land_clearance_nm)  # the land that Eq. 18 and 21 read
        self._encounter = encounter_constants(cfg.encounter, cfg.action_area)
        self._goal = w.route.shape[2] == 1  # with waypoints the World passes route points first (route.advance)
        self._pass = _sense_parallel if w._threads else _sense_serial

    def __call__(self, w: World) -> None:
        """Fill ``w``'s sensed arrays from its ship state: ``pos``, ``heading``, ``vel_kn``, ``sog_kn``, ``radar``,
        ``radar_hit``, ``radar_ship``, ``domain``, ``land_nm``, ``course`` and ``report`` (advancing ``enc_state``
        and ``course_log``); and, without waypoints, the goal geometry (``d_goal``, ``d_target``, ``d_to_go``,
        ``heading_error``)."""
        B, N, n = w.n_envs, w.n_ships, w.n_lines
        pos, heading, vel, sog = np.empty((B, N, 2)), np.empty((B, N)), np.empty((B, N, 2)), np.empty((B, N))
        lengths, hit, ship = np.empty((B, N, n)), np.empty((B, N, n), np.int8), np.empty((B, N, n), np.int32)
        domain, land, goal = np.empty((B, N, n)), np.empty((B, N)), np.empty((4, B, N))
        logged = w.course_log.steps > 1
        course_judged = np.empty((B, N)) if logged else heading  # one step: the heading itself
        chart, active = chart_ids(w.chart_id, B), np.ascontiguousarray(w.active)
        self._pass(
            w.grid.kernel_args(),  # a tuple of arrays, as numba's threads take it only at the top level
            (w.state.data, w.weather, pos, heading, vel, sog),
            (chart, pos, heading, active, *self._radar, lengths, hit, ship),
            (w.length_m, *w.domain_lines.tables, domain),
            (chart, pos, active, self._reach, land),
            (logged, w.course_log.log, w.course_log.next_slot(), heading, course_judged),
            encounter_args(pos, vel, course_judged, active, domain, w.enc_state, self._encounter, w.report),
            (self._goal, pos, heading, w.goal, w.route, np.ascontiguousarray(w.route_idx, np.int64), goal),
        )
        w.pos, w.heading, w.vel_kn, w.sog_kn = pos, heading, vel, sog
        w.radar, w.radar_hit, w.radar_ship, w.domain, w.land_nm = lengths, hit, ship, domain, land
        w.course = course_judged
        if self._goal:
            w.d_goal, w.d_target, w.d_to_go, w.heading_error = goal


@numba.njit(error_model="numpy")  # radar_env is inlined here, and its segment test divides by zero by design
def _sense_env(b, grid, motion, radar_in, domain, land, course_in, encounter_in, goal):
    """Env ``b``, in the order each part needs the one before: motion, radar, domain, land, course, encounters."""
    sensed_env(b, *motion)
    chart, pos, heading, active, sin_rel, cos_rel, range_nm, radius, sin_min_half, lengths, hit, ship = radar_in
    radar_env(
        b, grid, chart[b], pos, heading, active, sin_rel, cos_rel, range_nm, radius, sin_min_half, lengths, hit, ship
    )
    sog = motion[5]
    for i in range(sog.shape[1]):
        domain_lines_of(sog[b, i], domain[0][b, i], *domain[1:-1], domain[-1][b, i])
    nearest_env(b, grid, *land)
    if course_in[0]:
        log_and_mean_env(b, *course_in[1:])
    encounter_env(b, *encounter_in)
    if goal[0]:
        goal_env(b, *goal[1:])


def _compiled(stamp: str):
    """The serial and the threaded pass, with ``stamp`` in their closures: numba's cache index hashes it."""

    @numba.njit(cache=True, error_model="numpy")
    def serial(grid, motion, radar_in, domain, land, course_in, encounter_in, goal):
        assert stamp  # the closure's use: the kernels' sources
        for b in range(motion[0].shape[0]):
            _sense_env(b, grid, motion, radar_in, domain, land, course_in, encounter_in, goal)

    @numba.njit(cache=True, error_model="numpy", parallel=True)
    def threaded(grid, motion, radar_in, domain, land, course_in, encounter_in, goal):
        assert stamp
        # environments are independent, so threads change nothing in the result
        for b in numba.prange(motion[0].shape[0]):
            _sense_env(b, grid, motion, radar_in, domain, land, course_in, encounter_in, goal)

    return serial, threaded


KERNEL_MODULES = (dynamics, radar, ship_domain, segment_index, course, encounter, route)  # whose kernels it calls
_sense_serial, _sense_parallel = _compiled(sources_hash(KERNEL_MODULES))
