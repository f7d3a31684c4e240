"""Episode events of the World: how each ship's episode ends (``Outcome``) and what it earns, endings and rewards in one
compiled call (``Judge``, calling ``rewards.terms``' kernel per env); and what the World does with its hooks' answers
(``marine_marl.env.hooks``): new goals on arrival, traffic that enters and leaves, ships placed afresh."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numba
import numpy as np

from marine_marl.env.compiled import sources_hash
from marine_marl.rewards import terms
from marine_marl.rewards.terms import RewardTerms, reward_constants, rewards_env
from marine_marl.sensing.encounter import Encounter
from marine_marl.units import NM, kn_to_ms
from marine_marl.vessel.dynamics import ShipState

if TYPE_CHECKING:
    from marine_marl.env.world import World
    from marine_marl.scenario import Ship


class Outcome:
    """How each ship's episode ended (``World.outcome``)."""

    RUNNING, GOAL, COLLISION, GROUNDING, TIMEOUT = 0, 1, 2, 3, 4
    NAMES = ("running", "goal", "collision", "grounding", "timeout")


class Judge:
    """A step's endings and rewards (Eq. 18-23) for one World, in one compiled call; its fixed arguments made once."""

    def __init__(self, w: World):
        self._rewards = reward_constants(w.cfg.rewards, w.d_collision_nm, w.d_goal_nm)
        self._no_charge = np.zeros(w.real.shape)  # without the course authority nothing is taken off Eq. 20
        self._pass = _judge_parallel if w._threads else _judge_serial

    def __call__(self, w: World, was_active: np.ndarray, driven: np.ndarray) -> tuple:
        """(hit, grounded, reached, rewards): who collided, ran aground and reached the goal this step, in that order
        of precedence, (B, N) each, and the ``RewardTerms`` of the ships active before the step (``was_active``).
        Eq. 18's d is the range to the nearest obstacle, a live other ship or land; scripted TSs that pass through
        each other do not count for each other (``Scenario.ts_pass_through``)."""
        B, N = w.real.shape
        d_obstacle, flags, out = np.empty((B, N)), np.empty((3, B, N), np.bool_), np.empty((6, B, N))
        charge = self._no_charge if w.authority is None else np.ascontiguousarray(w.authority.charge, np.float64)
        self._pass(
            (w.active, was_active, w.pass_through_ts, driven, w.report.range_nm, w.land_nm, w.d_goal)
            + (w.d_collision_nm, w.d_goal_nm, d_obstacle, *flags),
            (d_obstacle, w.land_nm, w.d_to_go, w.prev_d_to_go, w.goal_steps, w.radar, w.domain, w.report.compliance)
            + (was_active, w.heading_error, charge, *self._rewards, out),
        )
        hit, grounded, reached = flags
        return hit, grounded, reached, RewardTerms(*out)


def _compiled(stamp: str):
    @numba.njit(cache=True)
    def serial(endings, rewards):
        assert stamp  # the closure's use: the kernels' sources (``compiled``)
        for b in range(endings[0].shape[0]):
            endings_env(b, *endings)
            rewards_env(b, *rewards)

    @numba.njit(cache=True, parallel=True)
    def threaded(endings, rewards):
        assert stamp
        # environments are independent, so threads change nothing in the result
        for b in numba.prange(endings[0].shape[0]):
            endings_env(b, *endings)
            rewards_env(b, *rewards)

    return serial, threaded


@numba.njit(cache=True)
def endings_env(
    b,
    active,
    was_active,
    pass_through,
    driven,
    range_nm,
    land_nm,
    d_goal,
    d_col,
    d_goal_nm,
    d_obstacle,
    hit,
    grounded,
    reached,
):
    """``Judge``'s endings of env ``b``."""
    N = active.shape[1]
    for i in range(N):
        nearest = np.inf
        ghost = pass_through[b, i] and not driven[b, i]  # a caller-driven ship is not on a fixed track
        for j in range(N):
            if j != i and active[b, j] and not (ghost and pass_through[b, j] and not driven[b, j]):
                nearest = min(nearest, range_nm[b, i, j])
        d_obstacle[b, i] = np.minimum(nearest, land_nm[b, i])
        hit[b, i] = was_active[b, i] and nearest <= d_col
        grounded[b, i] = was_active[b, i] and land_nm[b, i] <= d_col and not hit[b, i]
        reached[b, i] = was_active[b, i] and d_goal[b, i] <= d_goal_nm and not (hit[b, i] or grounded[b, i])


KERNEL_MODULES = (terms,)  # whose kernels the Judge calls
_judge_serial, _judge_parallel = _compiled(sources_hash(KERNEL_MODULES))


def settle(
    outcome: np.ndarray,
    hit: np.ndarray,
    grounded: np.ndarray,
    reached: np.ndarray,
    was_active: np.ndarray,
    active: np.ndarray,
    restarted: np.ndarray,
    steps: np.ndarray,
    max_steps: np.ndarray,
) -> tuple[np.ndarray, ...]:
    """(terminated, truncated, ended, collided, active) (B, N): ended by this step's collision, grounding or goal
    (the ``Judge``'s, after the hooks' say), or, still active, by the step cap (``steps`` and ``max_steps`` (B,));
    either; collided or aground; and active on the next step: active before it and not ended, or in an env
    ``restarted`` (B,) this step. Each ended ship's ``Outcome`` is written into ``outcome`` (B, N)."""
    flags = np.empty((5, *outcome.shape), np.bool_)
    codes = Outcome.COLLISION, Outcome.GROUNDING, Outcome.GOAL, Outcome.TIMEOUT
    _settle(outcome, hit, grounded, reached, was_active, active, restarted, steps, max_steps, codes, *flags)
    return tuple(flags)


@numba.njit(cache=True)
def _settle(
    outcome,
    hit,
    grounded,
    reached,
    was_active,
    active,
    restarted,
    steps,
    max_steps,
    codes,
    term,
    trunc,
    ended,
    hit_or_aground,
    now,
):
    for b in range(outcome.shape[0]):
        for i in range(outcome.shape[1]):
            term[b, i] = hit[b, i] or grounded[b, i] or reached[b, i]
            trunc[b, i] = was_active[b, i] and not term[b, i] and steps[b] >= max_steps[b]
            ended[b, i] = term[b, i] or trunc[b, i]
            hit_or_aground[b, i] = hit[b, i] or grounded[b, i]
            now[b, i] = (was_active[b, i] and not ended[b, i]) or (active[b, i] and restarted[b])
            if hit[b, i]:
                outcome[b, i] = codes[0]
            elif grounded[b, i]:
                outcome[b, i] = codes[1]
            elif reached[b, i]:
                outcome[b, i] = codes[2]
            elif trunc[b, i]:
                outcome[b, i] = codes[3]


def new_goals(w: World, reached: np.ndarray) -> None:
    """Draw a new goal for each ship that reached its own; its route becomes that goal alone."""
    for b, i in np.argwhere(reached):
        goal = np.asarray(w.hooks.goal_sampler(b, i, w.pos[b, i], w.rng[b]), dtype=np.float64)
        w.goal[b, i] = goal
        w.route[b, i] = goal
        w.route_idx[b, i] = w.route_len[b, i] - 1  # the route's last point, so nothing is left to pass
        w.leg_start[b, i] = w.pos[b, i]
        w.hold_heading[b, i] = np.arctan2(*(goal - w.pos[b, i]))
    w.goal_steps[reached] = 0
    w.goals_reached += reached


def traffic_done(w: World) -> np.ndarray:
    """(B, N): the TSs whose encounter with the own ship is over (opening, outside its action area) or that are past
    their goal (abaft the beam)."""
    rows = np.arange(w.n_envs)
    r = w.report
    opening = (r.tcpa_s[rows, w.own] <= 0.0) & ~r.in_action_area[rows, w.own]
    return opening | (np.abs(w.heading_error) > np.pi / 2)


def traffic_enters(w: World) -> bool:
    """Each offstage TS of an env whose own ship sails enters on the track ``ts_placer`` draws for it, if any.
    Whether any entered."""
    offstage = w.real & ~w.is_own & ~w.active & w.active[np.arange(w.n_envs), w.own][:, None]
    entered = False
    for b, i in np.argwhere(offstage):
        track = w.hooks.ts_placer(b, i, w)
        if track is not None:
            _enter(w, b, i, *track)
            entered = True
    return entered


def _enter(w: World, b: int, i: int, start, goal, speed_kn: float) -> None:
    """TS i of env b enters at ``start`` (nm), heading for ``goal`` at ``speed_kn``, its encounters forgotten: new
    traffic, not a manoeuvre."""
    start, goal = np.asarray(start, np.float64), np.asarray(goal, np.float64)
    psi = float(np.arctan2(*(goal - start)))
    fresh = ShipState.create(1, 1, x=start[0] * NM, y=start[1] * NM, psi=psi, u=kn_to_ms(speed_kn))
    w.state.data[b, i] = fresh.data[0, 0]
    w.pos[b, i] = start
    w.goal[b, i] = w.route[b, i] = goal
    w.leg_start[b, i] = start
    w.route_idx[b, i] = w.route_len[b, i] - 1
    w.hold_heading[b, i], w.hold_speed_kn[b, i] = psi, speed_kn
    w.command[b, i] = 0.0, speed_kn
    w.enc_state.encounter[b, i, :] = w.enc_state.encounter[b, :, i] = Encounter.NONE
    w.course_log.restart(b, i, psi)
    w.active[b, i], w.outcome[b, i] = True, Outcome.RUNNING


def place(w: World, b: int, ships: Sequence[Ship]) -> None:
    """Env b's ships start from ``ships`` (one per real ship, in order); a padded slot copies the last, as the World
    pads a scenario."""
    n = int(w.real[b].sum())
    if len(ships) != n:
        raise ValueError(f"ship_placer gave {len(ships)} ships for env {b}'s {n}")
    k = max(w.route.shape[2], *(len(s.route) for s in ships))
    if k > w.route.shape[2]:  # a longer route than any so far: every route padded with its goal
        grow = ((0, 0), (0, 0), (0, k - w.route.shape[2]), (0, 0))
        w.route, w.scenario_route = (np.pad(r, grow, mode="edge") for r in (w.route, w.scenario_route))
    for i in range(w.n_ships):
        s = ships[min(i, n - 1)]
        w.start[b, i] = s.start
        w.start_heading[b, i], w.start_speed_kn[b, i] = np.radians(s.heading_deg), s.speed_kn
        w.scenario_goal[b, i] = s.goal
        w.scenario_route[b, i] = [*s.route, *[s.goal] * (k - len(s.route))]
        w.route_len[b, i] = len(s.route)
        w.in_sight[b, i] = s.waypoints_in_sight
