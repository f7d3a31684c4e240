"""The batched core: many environments of ships advanced together, every array (n_envs, n_ships, ...).

One step: commands -> Fossen dynamics (vessel) -> sensing (radar lines, ship domain, encounters) -> events and
rewards (Eq. 18-23) -> observations (Eq. 14-16). The PettingZoo env is a World of one environment; training steps
hundreds at once through the same code. Environments may hold different scenarios (charts, ships) as long as the
ship count fits: smaller scenarios are padded with ships that never become active.

Ships that the caller does not drive in a step are driven by their scenario controller, batched per controller.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from marine_marl.controllers import POLICY_PREFIX, make_controller
from marine_marl.controllers.autopilot import Autopilot
from marine_marl.controllers.base import ShipView
from marine_marl.env.config import EnvConfig
from marine_marl.errors import InputError
from marine_marl.geo.segment_index import SegmentGrid
from marine_marl.layout import CONTACTS_LAYOUT, N_OS_STATE, OBS_LAYOUT, Layout, has_contacts
from marine_marl.rewards.terms import RewardTerms, compute_rewards
from marine_marl.scenario import Scenario
from marine_marl.sensing.encounter import Encounter, EncounterReport, EncounterState, assess_encounters
from marine_marl.sensing.radar import cast_radar
from marine_marl.sensing.ship_domain import domain_radii
from marine_marl.units import KN, NM, kn_to_ms, ms_to_kn, wrap_pi
from marine_marl.vessel import load_vessel_type
from marine_marl.vessel.disturbances import weather_array
from marine_marl.vessel.dynamics import ShipState, ground_velocity, vessel_params
from marine_marl.vessel.dynamics import step as dynamics_step

DUTY_TO_ACT = np.zeros(max(Encounter) + 1, bool)  # by Encounter: the observer must act (Rules 13-15)
DUTY_TO_ACT[[Encounter.HEAD_ON, Encounter.OVERTAKING, Encounter.CROSSING_GIVE_WAY]] = True


class Outcome:
    """How each ship's episode ended (``World.outcome``)."""

    RUNNING, GOAL, COLLISION, GROUNDING, TIMEOUT = 0, 1, 2, 3, 4
    NAMES = ("running", "goal", "collision", "grounding", "timeout")


def _sin_cos(angle) -> np.ndarray:
    """(2, ...) sine and cosine of ``angle`` (rad), for circular means."""
    return np.stack([np.sin(angle), np.cos(angle)])


@dataclass(eq=False)
class StepResult:
    obs: np.ndarray  # (B, N, n_lines + 5)
    rewards: RewardTerms  # each (B, N)
    terminated: np.ndarray  # (B, N) bool: ended this step by collision, grounding or goal
    truncated: np.ndarray  # (B, N) bool: reached the step cap this step
    ended: np.ndarray  # (B, N) bool: terminated | truncated
    reset: np.ndarray  # (B,) bool: restarted this step (autoreset); obs is the new episode's first


class World:
    """B environments of up to N ships each. ``scenarios`` gives each environment's scenario.

    ``goal_sampler(b, i, pos_nm, rng) -> (x, y)``, when given, turns arrival into a new goal instead of an ending (the
    training waters of §4.2): the ship collects the goal reward and sails on for the goal drawn for it.
    ``ts_placer(b, i, world) -> (start, goal, speed_kn) | None``, when set, makes the TSs traffic that comes and goes
    (the training waters' ``ts_arrival_s``): every TS starts offstage (inactive); each step, each offstage TS of an env
    whose own ship sails asks for a track and enters on it (None: it stays offstage); a TS leaves once its encounter
    with the own ship is over (past the CPA and outside the own ship's action area), at or past its goal, or when it
    ends (land, another TS).
    ``ship_placer(b, world) -> list[Ship] | None``, when set, places env b's ships afresh at every start of an episode
    (the training waters' ``new_ships``): start, heading, speed, goal and route of each of its ships, in their order
    (their vessels and controllers stay the scenario's); None keeps the placement it had.
    """

    def __init__(self, scenarios: Sequence[Scenario], config: EnvConfig | None = None, goal_sampler=None):
        self.cfg = cfg = config or EnvConfig()
        self.scenarios = list(scenarios)
        B, N = len(self.scenarios), max(len(s.ships) for s in self.scenarios)
        self.n_envs, self.n_ships = B, N
        d_col = {s.collision_distance_nm for s in self.scenarios}
        d_goal = {s.goal_distance_nm for s in self.scenarios}
        if len(d_col) > 1 or len(d_goal) > 1:
            raise InputError("scenarios batched together must share collision_distance_nm and goal_distance_nm")
        self.reward_cfg = cfg.rewards.model_copy(update={"d_collision_nm": d_col.pop(), "d_goal_nm": d_goal.pop()})
        c = self.reward_cfg.land_clearance_nm
        if 0.0 < c <= self.reward_cfg.d_collision_nm:  # the penalty grows from c to d_collision, so c must lie beyond
            raise InputError(
                f"{c} nm must exceed the collision distance ({self.reward_cfg.d_collision_nm} nm), or be 0 (off)",
                file=self.scenarios[0].name,
                key="rewards.land_clearance_nm",
            )
        self.n_lines = cfg.radar.n_lines
        self.bearings = cfg.radar.bearings()

        # charts: one segment grid per distinct chart, each environment naming its own
        charts, self.chart_id = [], np.zeros(B, np.int64)
        for b, sc in enumerate(self.scenarios):
            chart = sc.chart()
            if all(c is not chart for c in charts):
                charts.append(chart)
            self.chart_id[b] = next(k for k, c in enumerate(charts) if c is chart)
        self.charts = charts
        self.grid = SegmentGrid.concat([c.segment_grid(cfg.segment_cell_nm) for c in charts])

        # ships, padded to N; a padded slot copies the env's first ship and is never active
        self.ids = [[s.id for s in sc.ships] for sc in self.scenarios]
        self.real = np.array([[i < len(sc.ships) for i in range(N)] for sc in self.scenarios])
        ships = [[sc.ships[min(i, len(sc.ships) - 1)] for i in range(N)] for sc in self.scenarios]
        types = [[load_vessel_type(s.vessel) for s in row] for row in ships]
        self.vessels = np.array([[s.vessel for s in row] for row in ships])
        self.params = vessel_params(types, B)
        self.length_m = np.array([[t.length_m for t in row] for row in types])
        self.max_rudder_deg = np.array([[t.max_rudder_deg for t in row] for row in types])
        self.max_speed_kn = np.array([[t.max_speed_kn for t in row] for row in types])
        self.start = np.array([[s.start for s in row] for row in ships], dtype=np.float64)
        self.start_heading = np.radians([[s.heading_deg for s in row] for row in ships])
        self.start_speed_kn = np.array([[s.speed_kn for s in row] for row in ships], dtype=np.float64)
        self.goal = np.array([[s.goal for s in row] for row in ships], dtype=np.float64)
        k = max(len(s.route) for row in ships for s in row)
        self.route = np.array([[[*s.route, *[s.goal] * (k - len(s.route))] for s in row] for row in ships])
        self.route_len = np.array([[len(s.route) for s in row] for row in ships])
        self.in_sight = np.array([[s.waypoints_in_sight for s in row] for row in ships])
        self.controller_of = np.array([[s.controller for s in row] for row in ships])
        self.max_steps = np.array([sc.max_steps for sc in self.scenarios])
        self.dt_s = self.scenarios[0].dt_s
        if any(sc.dt_s != self.dt_s for sc in self.scenarios):
            raise InputError("scenarios batched together must share dt_s")

        self.controllers = []
        self.learned = np.zeros((B, N), bool)  # ships driven by a trained policy
        self._view_contacts = cfg.contacts  # also set by a policy trained with contacts (_policy)
        for name in np.unique(self.controller_of[self.real]):
            mask = self.real & (self.controller_of == name)
            if name == "external":
                continue
            if name.startswith(POLICY_PREFIX):
                self.controllers.append((self._policy(name, mask), mask))
                self.learned |= mask
            else:
                self.controllers.append((make_controller(name, self.vessels), mask))
        self.external = self.real & (self.controller_of == "external")
        self.own = np.array([next(i for i, s in enumerate(sc.ships) if s.role == "own") for sc in self.scenarios])
        self._is_own = np.zeros((B, N), bool)
        self._is_own[np.arange(B), self.own] = True
        self.goal_sampler = goal_sampler
        self.ts_placer = None
        self.ship_placer = None
        self._scenario_goal, self._scenario_route = self.goal.copy(), self.route.copy()
        self._env_idx, self._ship_idx = np.indices((B, N))
        self._threads = B >= cfg.threads_min_envs
        self._not_self = ~np.eye(N, dtype=bool)
        self._course_steps = max(1, round(self.cfg.encounter.course_window_s / self.dt_s))
        self._seed = 0
        self._autopilot = None  # built on first use (transit_autopilot): its yaw gain runs a turning trial

    # --- episode ----------------------------------------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> np.ndarray:
        """Start every environment's episode; ``seed`` fixes the sea state (wave phases). Returns observations."""
        if seed is not None:
            self._seed = int(seed)
        B, N = self.n_envs, self.n_ships
        seeds = [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(self._seed).spawn(B)]
        self.weather = np.vstack([weather_array(sc.disturbances, 1, seed=sd) for sc, sd in zip(self.scenarios, seeds)])
        self.state = ShipState.create(B, N)  # filled in by _restart
        self.t = 0.0
        self.steps = np.zeros(B, np.int64)
        self.active = self.real.copy()
        self.outcome = np.zeros((B, N), np.int8)
        self.route_idx = np.zeros((B, N), np.int64)
        self.leg_start = self.start.copy()
        self.command = np.stack([np.zeros((B, N)), self.start_speed_kn], axis=-1)  # [rudder deg, speed kn]
        self.on_autopilot = np.zeros((B, N), bool)  # the rudder in force is the transit autopilot's
        self.enc_state = EncounterState.zeros(B, N)
        self.report = EncounterReport.empty(B, N)
        self._heading_log = np.zeros((self._course_steps, 2, B, N))  # sin, cos of the last headings: the course
        self._log_i = 0
        self.collided = np.zeros((B, N), bool)
        self.needs_reset = np.zeros(B, bool)
        self.goal_steps = np.zeros((B, N), np.int64)  # m of Eq. 22: steps since the start or the last goal
        self.goals_reached = np.zeros((B, N), np.int64)
        self.hold_heading = self.start_heading.copy()
        self.hold_speed_kn = self.start_speed_kn.copy()
        self.rng = [np.random.default_rng(s) for s in np.random.SeedSequence([self._seed, 1]).spawn(B)]
        self._restart(np.ones(B, bool))
        self._sense()
        self.prev_d_to_go = self.d_to_go.copy()
        return self.observations()

    def _restart(self, envs: np.ndarray) -> None:
        """Put the environments selected by ``envs`` (B,) back at their scenario's start (or, with ``ship_placer``, at
        a new one)."""
        if self.ship_placer is not None:
            for b in np.flatnonzero(envs):
                ships = self.ship_placer(b, self)
                if ships is not None:
                    self._place(b, ships)
        self.state.data[envs] = ShipState.create(
            int(envs.sum()),
            self.n_ships,
            x=self.start[envs, :, 0] * NM,
            y=self.start[envs, :, 1] * NM,
            psi=wrap_pi(self.start_heading[envs]),
            u=kn_to_ms(self.start_speed_kn[envs]),
        ).data
        self.steps[envs] = 0
        self.goal_steps[envs] = 0
        self.goals_reached[envs] = 0
        self.goal[envs], self.route[envs] = self._scenario_goal[envs], self._scenario_route[envs]
        self.hold_heading[envs] = self.start_heading[envs]
        self.hold_speed_kn[envs] = self.start_speed_kn[envs]
        self.active[envs] = self.real[envs] & (self._is_own[envs] | (self.ts_placer is None))  # traffic: offstage
        self.outcome[envs] = Outcome.RUNNING
        self.route_idx[envs] = 0
        self.leg_start[envs] = self.start[envs]
        self.command[envs, :, 0] = 0.0
        self.command[envs, :, 1] = self.start_speed_kn[envs]
        self.enc_state.reset(envs)
        self._heading_log[:, :, envs] = _sin_cos(wrap_pi(self.start_heading[envs]))
        self.collided[envs] = False
        for controller, _ in self.controllers:
            controller.reset((self.n_envs, self.n_ships), envs)

    def step(
        self, actions: np.ndarray | None = None, driven: np.ndarray | None = None, autoreset: bool = False
    ) -> StepResult:
        """Advance every environment by one decision interval.

        ``actions`` (B, N, 2) [rudder deg, speed kn] for the ships marked in ``driven`` (B, N); out-of-box values are
        clipped, non-finite ones raise. Every other active ship runs its scenario controller.

        ``autoreset``: an environment whose ships have all ended is restarted on the next step (Gymnasium's next-step
        autoreset): that step returns its initial observation, flagged in ``StepResult.reset``, with no rewards and
        no endings, and ignores its actions.
        """
        B, N = self.n_envs, self.n_ships
        driven = np.zeros((B, N), bool) if driven is None else np.asarray(driven, bool) & self.active
        command = self.command.copy()
        on_autopilot = np.zeros((B, N), bool)
        if driven.any():
            a = np.asarray(actions, dtype=np.float64)
            bad = driven & ~np.isfinite(a).all(axis=-1)
            if bad.any():
                b, i = np.argwhere(bad)[0]
                raise InputError(f"action {a[b, i].tolist()} for agent {self.ids[b][i]!r} is not finite")
            rudder = np.clip(a[..., 0], -self.max_rudder_deg, self.max_rudder_deg)
            speed = np.clip(a[..., 1], 0.0, self.max_speed_kn)
            speed = self._authorised_speed(speed)
            command[..., 0] = np.where(driven, rudder, command[..., 0])
            command[..., 1] = np.where(driven, speed, command[..., 1])
        scripted = self.active & ~driven
        missing = scripted & self.external
        if missing.any():
            b, i = np.argwhere(missing)[0]
            raise InputError(f"agent {self.ids[b][i]!r} has controller 'external' and needs an action every step")
        if scripted.any():
            view = self.view()
            for controller, mask in self.controllers:
                rows = scripted & mask
                if rows.any():
                    command = np.where(rows[..., None], controller.act(view), command)
            learned = scripted & self.learned
            if learned.any():  # §3.3.2 holds for trained policies too
                command[..., 1] = np.where(learned, self._authorised_speed(command[..., 1]), command[..., 1])
                if self.cfg.transit_autopilot:
                    on_autopilot = self._in_transit(learned)
                    command[..., 0] = np.where(on_autopilot, self._transit_rudder(), command[..., 0])
        self.command = np.where(self.active[..., None], command, self.command)
        self.on_autopilot = on_autopilot

        dynamics_step(
            self.state,
            self.params,
            np.radians(self.command[..., 0]),
            kn_to_ms(self.command[..., 1]),
            self.t,
            self.dt_s,
            self.weather,
            self.cfg.max_substep_s,
            parallel=self._threads,
        )
        self.t += self.dt_s
        self.steps += 1
        self.goal_steps += 1
        restart = self.needs_reset.copy()
        if restart.any():
            self._restart(restart)
        was_active = self.active & ~restart[:, None]
        self._sense()
        result = self._events(was_active, restart)
        self.needs_reset = ~self.active.any(axis=1) if autoreset else self.needs_reset
        return result

    # --- sensing and events -----------------------------------------------------------------------------------------
    def _sense(self) -> None:
        cfg = self.cfg
        self.pos = self.state.data[..., :2] / NM  # x, y lead the state row
        self.heading = self.state.psi.copy()
        ve, vn = ground_velocity(self.state, self.weather)
        self.vel_kn = np.stack([ve, vn], axis=-1) / KN
        self.sog_kn = np.hypot(ve, vn) / KN
        self.radar, self.radar_hit, self.radar_ship = cast_radar(
            self.grid, self.chart_id, self.pos, self.heading, self.active, cfg.radar, parallel=self._threads
        )
        self.domain = domain_radii(self.sog_kn, self.length_m, self.bearings, cfg.domain)
        self.land_nm = self.grid.nearest_distance(
            self.chart_id,
            self.pos,
            self.active,
            max(2.0 * self.reward_cfg.d_collision_nm, self.reward_cfg.land_clearance_nm),
        )
        self.course = self._course()
        assess_encounters(
            self.pos,
            self.vel_kn,
            self.course,
            self.active,
            self.domain,
            self.enc_state,
            cfg.encounter,
            cfg.action_area,
            out=self.report,
        )
        # route following: a route point within the acceptance circle is passed, the next one steered for
        if self.route.shape[2] > 1:
            target = self.target
            passed = (
                np.hypot(target[..., 0] - self.pos[..., 0], target[..., 1] - self.pos[..., 1])
                < cfg.waypoint_acceptance_nm
            ) & (self.route_idx < self.route_len - 1)
            self.leg_start = np.where(passed[..., None], target, self.leg_start)
            self.route_idx = self.route_idx + passed
            if self.in_sight.any():  # a later route point in sight is steered for at once
                ahead = self.grid.farthest_in_sight(
                    self.chart_id,
                    self.pos,
                    self.route,
                    self.route_idx,
                    self.route_len,
                    self.active & self.in_sight,
                    cfg.route_sight_clearance_nm,
                )
                skipped = ahead > self.route_idx
                self.leg_start = np.where(skipped[..., None], self.pos, self.leg_start)
                self.route_idx = ahead
        self._goal_geometry()

    @property
    def target(self) -> np.ndarray:
        """(B, N, 2) nm: the route point each ship steers for."""
        return self.route[self._env_idx, self._ship_idx, self.route_idx]

    def _events(self, was_active: np.ndarray, restarted: np.ndarray) -> StepResult:
        d_col = self.reward_cfg.d_collision_nm
        others = self.active[:, None, :] & self._not_self
        ship_nm = np.where(others, self.report.range_nm, np.inf).min(axis=-1)
        hit_ship = was_active & (ship_nm <= d_col)
        grounded = was_active & (self.land_nm <= d_col) & ~hit_ship
        reached = was_active & (self.d_goal <= self.reward_cfg.d_goal_nm) & ~hit_ship & ~grounded
        rewards = compute_rewards(
            np.minimum(ship_nm, self.land_nm),
            self.land_nm,
            self.d_to_go,
            self.prev_d_to_go,
            self.goal_steps,
            self.radar,
            self.domain,
            self.report.compliance,
            was_active,
            self.heading_error,
            self.reward_cfg,
        )
        leaving = None
        if self.ts_placer is not None:
            leaving = was_active & ~self._is_own & ~hit_ship & ~grounded & (reached | self._traffic_done())
            reached &= ~leaving
        if self.goal_sampler is not None and reached.any():
            self._new_goals(reached)
            reached = np.zeros_like(reached)
        terminated = hit_ship | grounded | reached
        truncated = was_active & ~terminated & (self.steps[:, None] >= self.max_steps[:, None])
        self.collided = hit_ship | grounded
        self.outcome[hit_ship] = Outcome.COLLISION
        self.outcome[grounded] = Outcome.GROUNDING
        self.outcome[reached] = Outcome.GOAL
        self.outcome[truncated] = Outcome.TIMEOUT
        obs = self.observations()  # the last observation of an ended ship still shows how it ended
        ended = terminated | truncated
        self.active = (was_active & ~ended) | (self.active & restarted[:, None])
        if self.cfg.episode_end == "own":  # the episode is the own ship's: the others stop with it
            own_ended = ended[np.arange(self.n_envs), self.own]
            self.active[own_ended] = False
        if leaving is not None:
            self.active &= ~leaving
            self._traffic_enters()
        self.prev_d_to_go = self.d_to_go.copy()
        return StepResult(obs, rewards, terminated, truncated, ended, restarted)

    def _new_goals(self, reached: np.ndarray) -> None:
        """Draw a new goal for each ship that reached its own; its route becomes that goal alone."""
        for b, i in np.argwhere(reached):
            goal = np.asarray(self.goal_sampler(b, i, self.pos[b, i], self.rng[b]), dtype=np.float64)
            self.goal[b, i] = goal
            self.route[b, i] = goal
            self.route_idx[b, i] = self.route_len[b, i] - 1  # the route's last point, so nothing is left to pass
            self.leg_start[b, i] = self.pos[b, i]
            self.hold_heading[b, i] = np.arctan2(*(goal - self.pos[b, i]))
        self.goal_steps[reached] = 0
        self.goals_reached += reached
        self._goal_geometry()

    def _traffic_done(self) -> np.ndarray:
        """(B, N): the TSs whose encounter with the own ship is over (opening, outside its action area) or that are
        past their goal (abaft the beam)."""
        rows = np.arange(self.n_envs)
        r = self.report
        opening = (r.tcpa_s[rows, self.own] <= 0.0) & ~r.in_action_area[rows, self.own]
        return opening | (np.abs(self.heading_error) > np.pi / 2)

    def _traffic_enters(self) -> None:
        """Each offstage TS of an env whose own ship sails enters on the track ``ts_placer`` draws for it, if any."""
        offstage = self.real & ~self._is_own & ~self.active & self.active[np.arange(self.n_envs), self.own][:, None]
        entered = False
        for b, i in np.argwhere(offstage):
            track = self.ts_placer(b, i, self)
            if track is not None:
                self._enter(b, i, *track)
                entered = True
        if entered:
            self._goal_geometry()

    def _course(self) -> np.ndarray:
        """The course (B, N) the encounters are judged by: the mean heading over the last ``course_window_s``, so
        that a ship yawing to and fro about a steady course keeps it (Rule 17) and is judged by it (Rules 13-15)."""
        if self._course_steps == 1:
            return self.heading
        self._heading_log[self._log_i % self._course_steps] = _sin_cos(self.heading)
        self._log_i += 1
        sin, cos = self._heading_log.sum(axis=0)
        return np.arctan2(sin, cos)

    def _place(self, b: int, ships: Sequence) -> None:
        """Env b's ships start from ``ships`` (one per real ship, in order); a padded slot copies the last, as in
        ``__init__``."""
        n = int(self.real[b].sum())
        if len(ships) != n:
            raise ValueError(f"ship_placer gave {len(ships)} ships for env {b}'s {n}")
        k = max(self.route.shape[2], *(len(s.route) for s in ships))
        if k > self.route.shape[2]:  # a longer route than any so far: every route padded with its goal
            grow = ((0, 0), (0, 0), (0, k - self.route.shape[2]), (0, 0))
            self.route, self._scenario_route = (
                np.pad(r, grow, mode="edge") for r in (self.route, self._scenario_route)
            )
        for i in range(self.n_ships):
            s = ships[min(i, n - 1)]
            self.start[b, i] = s.start
            self.start_heading[b, i], self.start_speed_kn[b, i] = np.radians(s.heading_deg), s.speed_kn
            self._scenario_goal[b, i] = s.goal
            self._scenario_route[b, i] = [*s.route, *[s.goal] * (k - len(s.route))]
            self.route_len[b, i] = len(s.route)
            self.in_sight[b, i] = s.waypoints_in_sight

    def _enter(self, b: int, i: int, start, goal, speed_kn: float) -> None:
        """TS i of env b enters at ``start`` (nm), heading for ``goal`` at ``speed_kn``, its encounters forgotten:
        new traffic, not a manoeuvre."""
        start, goal = np.asarray(start, np.float64), np.asarray(goal, np.float64)
        psi = float(np.arctan2(*(goal - start)))
        fresh = ShipState.create(1, 1, x=start[0] * NM, y=start[1] * NM, psi=psi, u=kn_to_ms(speed_kn))
        self.state.data[b, i] = fresh.data[0, 0]
        self.pos[b, i] = start
        self.goal[b, i] = self.route[b, i] = goal
        self.leg_start[b, i] = start
        self.route_idx[b, i] = self.route_len[b, i] - 1
        self.hold_heading[b, i], self.hold_speed_kn[b, i] = psi, speed_kn
        self.command[b, i] = 0.0, speed_kn
        self.enc_state.encounter[b, i, :] = self.enc_state.encounter[b, :, i] = Encounter.NONE
        self._heading_log[:, :, b, i] = _sin_cos(psi)
        self.active[b, i], self.outcome[b, i] = True, Outcome.RUNNING

    # --- what agents and controllers see ----------------------------------------------------------------------------
    def _authorised_speed(self, speed: np.ndarray) -> np.ndarray:
        """The commanded speed (B, N) a learning ship gets for the ``speed`` it asks (§3.3.2): ``free_speed_kn``
        while no TS is in its action area; with ``speed_authority`` "duty", also the speed it had while the TSs in
        it set no duty to act (none head-on, overtaken or to give way to, none in its domain): Rule 17 stands it on."""
        if self.cfg.free_speed_kn is None:
            return speed
        crowded = self.report.n_in_action_area > 0
        if self.cfg.speed_authority == "duty":
            duty = DUTY_TO_ACT[self.enc_state.encounter].any(axis=-1) | self.report.in_danger
            speed = np.where(crowded & ~duty, self.command[..., 1], speed)
        return np.where(crowded, speed, self.cfg.free_speed_kn)

    def _in_transit(self, learned: np.ndarray) -> np.ndarray:
        """(B, N) the policy-driven ships in transit (``transit_autopilot``): no TS in the action area, which times
        collision avoidance (§2.2), and the point steered for in sight, so that no land needs avoiding on the way."""
        free = learned & (self.report.n_in_action_area == 0)
        if not free.any():
            return free
        return free & self.grid.in_sight(self.chart_id, self.pos, self.target, free, self.cfg.route_sight_clearance_nm)

    def _transit_rudder(self) -> np.ndarray:
        """(B, N) deg: the autopilot's rudder toward the point each ship steers for."""
        if self._autopilot is None:
            self._autopilot = Autopilot(self.vessels)
        return self._autopilot.rudder_deg(
            self.heading, self.heading + self.heading_error, self.sog_kn, self.max_rudder_deg, self.dt_s
        )

    def observations(self, contacts: bool | None = None) -> np.ndarray:
        """(B, N, n_lines + 5): Eq. 15's radar lengths (nm) and Eq. 16's [δ (deg), v (kn), ψ error (deg), d (nm), D];
        with ``contacts`` (default ``cfg.contacts``), then the n_lines x 3 of ``radar_contacts``."""
        n = self.n_lines
        contacts = self._contacts(contacts)
        obs = np.empty((self.n_envs, self.n_ships, n + N_OS_STATE + (3 * n if contacts else 0)))
        obs[..., :n] = self.radar
        obs[..., n : n + 2] = self.command
        obs[..., n + 2] = np.degrees(self.heading_error)
        obs[..., n + 3] = np.minimum(self.d_target, self.cfg.goal_distance_cap_nm)
        obs[..., n + 4] = self.collided
        if contacts:
            obs[..., n + N_OS_STATE :] = self.radar_contacts()
        return obs

    def _contacts(self, contacts: bool | None) -> bool:
        """Whether an observation includes the radar contacts: as asked, else as ``cfg.contacts`` says."""
        return self.cfg.contacts if contacts is None else contacts

    def radar_contacts(self) -> np.ndarray:
        """(B, N, 3 n_lines): per radar line, what ARPA tracking gives of the ship it sees: 1 for a ship (0 for land
        or nothing), then its velocity relative to the observer along the line, + closing (kn), then across it,
        + moving clockwise round the observer (kn), each clipped to twice the fastest ship's speed (the bound of
        ``observation_bounds``, which a current could otherwise push past); 0 on lines that see no ship. Blocks of
        n_lines each."""
        B, N, n = self.radar_ship.shape
        out = np.zeros((B, N, 3, n))
        b, i, m = np.nonzero(self.radar_ship >= 0)  # the few lines that see a ship: computed there alone
        rel = self.vel_kn[b, self.radar_ship[b, i, m]] - self.vel_kn[b, i]  # (k, 2) east, north
        line = self.heading[b, i] + self.bearings[m]  # compass bearing of each line
        east, north = np.sin(line), np.cos(line)
        lim = 2.0 * float(self.max_speed_kn.max())
        out[b, i, 0, m] = 1.0
        out[b, i, 1, m] = np.clip(-(rel[:, 0] * east + rel[:, 1] * north), -lim, lim)
        out[b, i, 2, m] = np.clip(rel[:, 0] * north - rel[:, 1] * east, -lim, lim)  # the line turned 90° clockwise
        return out.reshape(B, N, 3 * n)

    def _goal_geometry(self) -> None:
        """Each ship's distance to its goal (nm, the ending's), to the route point it steers for (nm) and heading error
        ψ_e to that point (Eq. 16, rad: its bearing minus the heading, + when it is to starboard), the observation's,
        and the distance to go (nm, on to that point and along the rest of the route), Eq. 19-20's, (B, N). Without
        waypoints the route point is the goal and the three distances are one."""
        dx, dy = self.goal[..., 0] - self.pos[..., 0], self.goal[..., 1] - self.pos[..., 1]
        self.d_goal = self.d_target = self.d_to_go = np.hypot(dx, dy)
        if self.route.shape[2] > 1:  # a waypoint stands in for the goal until it is passed
            dx, dy = self.target[..., 0] - self.pos[..., 0], self.target[..., 1] - self.pos[..., 1]
            self.d_target = np.hypot(dx, dy)
            legs = np.hypot(*np.moveaxis(np.diff(self.route, axis=2), -1, 0))  # (B, N, K - 1)
            beyond = np.cumsum(legs[..., ::-1], axis=-1)[..., ::-1]  # route length from point j to the goal
            beyond = np.concatenate([beyond, np.zeros_like(beyond[..., :1])], axis=-1)
            self.d_to_go = self.d_target + np.take_along_axis(beyond, self.route_idx[..., None], -1)[..., 0]
        self.heading_error = wrap_pi(np.arctan2(dx, dy) - self.heading)

    def observation_bounds(self, contacts: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(low, high), each the width of ``observations(contacts)``, shared by every ship (the largest vessel's
        limits; a contact's relative speed is at most twice the fastest ship's)."""
        r, s = float(self.max_rudder_deg.max()), float(self.max_speed_kn.max())
        n = self.n_lines
        low = np.r_[np.zeros(n), -r, 0.0, -180.0, 0.0, 0.0]
        high = np.r_[np.full(n, self.cfg.radar.range_nm), r, s, 180.0, self.cfg.goal_distance_cap_nm, 1.0]
        if self._contacts(contacts):
            low = np.r_[low, np.zeros(n), np.full(2 * n, -2.0 * s)]
            high = np.r_[high, np.ones(n), np.full(2 * n, 2.0 * s)]
        return low, high

    def layout(self, contacts: bool | None = None):
        """The observation/action layout a trained policy must have been trained on (with ``contacts``, default
        ``cfg.contacts``, that of ``observations(contacts)``)."""
        contacts = self._contacts(contacts)
        low, high = self.observation_bounds(contacts)
        r, v = float(self.max_rudder_deg.min()), float(self.max_speed_kn.min())
        name = CONTACTS_LAYOUT if contacts else OBS_LAYOUT
        return Layout(
            f"{name}:{self.n_lines}", len(low), 2, tuple(low.tolist()), tuple(high.tolist()), (-r, 0.0), (r, v)
        )

    def _policy(self, spec: str, mask: np.ndarray):
        from marine_marl.controllers.policy import PolicyController

        path = Path(spec[len(POLICY_PREFIX) :])
        if not path.is_absolute() and not path.is_file():
            b = int(np.argwhere(mask)[0][0])
            path = self.scenarios[b]._base_dir / path
        controller = PolicyController(path, lambda name: self.layout(has_contacts(name)))
        self._view_contacts |= controller.policy.contacts
        return controller

    def view(self) -> ShipView:
        return ShipView(
            dt_s=self.dt_s,
            pos=self.pos,
            heading=self.heading,
            yaw_rate=self.state.r,
            speed_kn=ms_to_kn(self.state.u),
            target=self.target,
            leg_start=self.leg_start,
            hold_heading=self.hold_heading,
            hold_speed_kn=self.hold_speed_kn,
            max_rudder_deg=self.max_rudder_deg,
            max_speed_kn=self.max_speed_kn,
            active=self.active,
            radar_nm=self.radar,
            encounters=self.report,
            encounter=self.enc_state.encounter,
            observation=self.observations(self._view_contacts) if self.learned.any() else None,
        )
