"""The batched core: many environments of ships advanced together, every array (n_envs, n_ships, ...).

One step: commands (``commands``) -> Fossen dynamics (``vessel``) -> sensing (radar lines, ship domain, encounters,
goal geometry: one compiled pass, ``sense``; route following, ``route``) -> endings and rewards (Eq. 18-23, one
compiled pass, ``events.Judge``) -> observations (Eq. 14-16, ``observation``). The PettingZoo env is a World of
one environment; training steps hundreds at once through the same code. Environments may hold different scenarios
(charts, ships) as long as the ship count fits: smaller scenarios are padded with ships that never become active.

Ships that the caller does not drive in a step are driven by their scenario controller, batched per controller. The
training waters change how episodes go through ``WorldHooks`` (``hooks``), given to the constructor.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from marine_marl.controllers import EXTERNAL, make_controllers
from marine_marl.controllers.base import ShipView
from marine_marl.env import events, route
from marine_marl.env.checks import check_seed, step_inputs
from marine_marl.env.commands import TransitAutopilot, authorise_speed, caller_command
from marine_marl.env.config import EnvConfig
from marine_marl.env.course_authority import CourseAuthority
from marine_marl.env.events import Outcome
from marine_marl.env.hooks import WorldHooks
from marine_marl.env.observation import Observer
from marine_marl.env.sense import Sensing
from marine_marl.errors import InputError
from marine_marl.geo.segment_index import SegmentGrid
from marine_marl.layout import Layout
from marine_marl.rewards.terms import RewardTerms
from marine_marl.scenario import Scenario
from marine_marl.sensing.course import CourseLog
from marine_marl.sensing.encounter import EncounterReport, EncounterState
from marine_marl.sensing.ship_domain import DomainLines
from marine_marl.units import KN, NM, kn_to_ms, wrap_pi
from marine_marl.vessel import dynamics, load_vessel_type
from marine_marl.vessel.disturbances import weather_array
from marine_marl.vessel.dynamics import ShipState, vessel_params

__all__ = ["Outcome", "StepResult", "World"]

COMMAND_SI = np.array([np.pi / 180.0, KN])  # [rudder deg, speed kn] to [rad, m/s], as np.radians and kn_to_ms


@dataclass(eq=False)
class StepResult:
    obs: np.ndarray  # (B, N, n_lines + 5)
    rewards: RewardTerms  # each (B, N)
    terminated: np.ndarray  # (B, N) bool: ended this step by collision, grounding or goal
    truncated: np.ndarray  # (B, N) bool: reached the step cap this step
    ended: np.ndarray  # (B, N) bool: terminated | truncated
    reset: np.ndarray  # (B,) bool: restarted this step (autoreset); obs is the new episode's first


class World:
    """B environments of up to N ships each. ``scenarios`` gives each environment's scenario; ``hooks`` the training
    waters' protocol (``WorldHooks``: new goals on arrival, traffic, fresh placements), none by default."""

    def __init__(self, scenarios: Sequence[Scenario], config: EnvConfig | None = None, hooks: WorldHooks | None = None):
        self.cfg = cfg = config or EnvConfig()
        self.hooks = hooks or WorldHooks()
        self.scenarios = list(scenarios)
        B, N = len(self.scenarios), max(len(s.ships) for s in self.scenarios)
        self.n_envs, self.n_ships = B, N
        d_col = {s.collision_distance_nm for s in self.scenarios}
        d_goal = {s.goal_distance_nm for s in self.scenarios}
        if len(d_col) > 1 or len(d_goal) > 1:
            raise InputError("scenarios batched together must share collision_distance_nm and goal_distance_nm")
        self.d_collision_nm, self.d_goal_nm = d_col.pop(), d_goal.pop()  # Eq. 18's, the scenario's (Table 2)
        c = cfg.rewards.land_clearance_nm
        if 0.0 < c <= self.d_collision_nm:  # the penalty grows from c to d_collision, so c must lie beyond
            raise InputError(
                f"{c} nm must exceed the collision distance ({self.d_collision_nm} nm), or be 0 (off)",
                file=self.scenarios[0].name,
                key="rewards.land_clearance_nm",
            )
        self.n_lines = cfg.radar.n_lines
        self.bearings = cfg.radar.bearings()
        self.dt_s = self.scenarios[0].dt_s
        if any(sc.dt_s != self.dt_s for sc in self.scenarios):
            raise InputError("scenarios batched together must share dt_s")

        # charts: one segment grid per distinct chart, each environment naming its own
        self.grid, self.chart_id, self.charts = SegmentGrid.of_charts(
            [sc.chart() for sc in self.scenarios], cfg.segment_cell_nm
        )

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
        self.scenario_goal = np.array([[s.goal for s in row] for row in ships], dtype=np.float64)
        k = max(len(s.route) for row in ships for s in row)
        self.scenario_route = np.array([[[*s.route, *[s.goal] * (k - len(s.route))] for s in row] for row in ships])
        self.goal, self.route = self.scenario_goal.copy(), self.scenario_route.copy()
        self.route_len = np.array([[len(s.route) for s in row] for row in ships])
        self.in_sight = np.array([[s.waypoints_in_sight for s in row] for row in ships])
        self.max_steps = np.array([sc.max_steps for sc in self.scenarios])
        self.own = np.array([next(i for i, s in enumerate(sc.ships) if s.role == "own") for sc in self.scenarios])
        self.is_own = np.zeros((B, N), bool)
        self.is_own[np.arange(B), self.own] = True

        self.observer = Observer(cfg, self.bearings, self.max_rudder_deg, self.max_speed_kn)
        self.domain_lines = DomainLines(cfg.domain, self.bearings)  # Eq. 1 on the radar's lines

        # controllers, one per name and settings, each driving the ships that name it
        self.external = self.real & np.array([[s.controller_name == EXTERNAL for s in row] for row in ships])
        base_dirs = [sc.base_dir for sc in self.scenarios]
        self.controllers = make_controllers(
            ships, self.real & ~self.external, self.vessels, self.observer.layout_named, base_dirs
        )
        self.learned = np.zeros((B, N), bool)  # ships driven by a trained policy
        self.view_contacts = cfg.contacts  # a policy trained with the radar contacts sees them too
        for controller, mask in self.controllers:
            if controller.learned:
                self.learned |= mask
                self.view_contacts |= controller.contacts
        # scripted TSs that pass through each other (Scenario.ts_pass_through): fixed tracks, as the paper's TSs
        pass_through = np.array([sc.ts_pass_through for sc in self.scenarios])
        self.pass_through_ts = self.real & ~self.is_own & ~self.external & ~self.learned & pass_through[:, None]
        self.transit = TransitAutopilot(self.vessels, self.grid, self.chart_id, cfg.route_sight_clearance_nm)
        self.authority = (
            CourseAuthority(cfg.course_authority, cfg.encounter, B, N) if cfg.course_authority.enabled else None
        )

        self._threads = B >= cfg.threads_min_envs
        self._sense_pass = Sensing(self)
        self._judge = events.Judge(self)
        self._course_steps = max(1, round(cfg.encounter.course_window_s / self.dt_s))
        self._seed = 0
        self.state = None  # set by reset

    # --- episode ----------------------------------------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> np.ndarray:
        """Start every environment's episode; ``seed`` fixes the sea state (wave phases). Returns observations."""
        if seed is not None:
            self._seed = check_seed(seed)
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
        self.transit_teacher = None  # with transit_autopilot_learning, (B, N): its rudder (deg) for learning ships
        self.enc_state = EncounterState.zeros(B, N)
        self.report = EncounterReport.empty(B, N)
        self.course_log = CourseLog(self._course_steps, B, N)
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
        """Put the environments selected by ``envs`` (B,) back at their scenario's start (or, with the
        ``ship_placer`` hook, at a new one)."""
        if self.hooks.ship_placer is not None:
            for b in np.flatnonzero(envs):
                ships = self.hooks.ship_placer(b, self)
                if ships is not None:
                    events.place(self, b, ships)
        start, heading, speed = self.start[envs], wrap_pi(self.start_heading[envs]), self.start_speed_kn[envs]
        self.state.data[envs] = ShipState.create(
            int(envs.sum()), self.n_ships, x=start[..., 0] * NM, y=start[..., 1] * NM, psi=heading, u=kn_to_ms(speed)
        ).data
        self.steps[envs] = 0
        self.goal_steps[envs] = 0
        self.goals_reached[envs] = 0
        self.goal[envs], self.route[envs] = self.scenario_goal[envs], self.scenario_route[envs]
        self.hold_heading[envs] = self.start_heading[envs]
        self.hold_speed_kn[envs] = self.start_speed_kn[envs]
        traffic = self.hooks.ts_placer is not None  # traffic starts offstage
        self.active[envs] = self.real[envs] & (self.is_own[envs] | (not traffic))
        self.outcome[envs] = Outcome.RUNNING
        self.route_idx[envs] = 0
        self.leg_start[envs] = self.start[envs]
        self.command[envs, :, 0] = 0.0
        self.command[envs, :, 1] = speed
        self.enc_state.reset(envs)
        self.course_log.reset(envs, heading)
        self.collided[envs] = False
        if self.authority is not None:
            self.authority.reset(envs)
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
        if self.state is None:
            raise InputError("World.step() before World.reset(): reset the world first")
        actions, driven = step_inputs(actions, driven, self.real.shape)
        driven = driven & self.active  # a new array: the caller keeps its own
        self._command(actions, driven)
        si = self.command * COMMAND_SI  # [rad, m/s], one product for both columns
        dynamics.advance(
            self.state,
            self.params,
            si[..., 0],
            si[..., 1],
            self.active,  # ended, offstage and padded ships stay where they are
            self.t,
            self.dt_s,
            self.weather,
            self.cfg.max_substep_s,
            self._threads,
        )
        self.t += self.dt_s
        self.steps += 1
        self.goal_steps += 1
        restart = self.needs_reset.copy()
        if np.count_nonzero(restart):  # on a step's small masks, 2.5x cheaper than .any()
            self._restart(restart)
        was_active = self.active & ~restart[:, None]
        self._sense()
        result = self._events(was_active, restart, driven)
        self.needs_reset = ~self.active.any(axis=1) if autoreset else self.needs_reset
        return result

    # --- the parts of a step ----------------------------------------------------------------------------------------
    def _command(self, actions, driven: np.ndarray) -> None:
        """The commands in force this step: the caller's for the ``driven`` ships, the controllers' for the other
        active ones, a learning ship's shaped by §3.3.2's speed rule and the transit autopilot (``commands``)."""
        command = self.command.copy()
        on_autopilot = np.zeros(self.real.shape, bool)
        if np.count_nonzero(driven):
            bad = caller_command(command, actions, driven, self.max_rudder_deg, self.max_speed_kn)
            if bad is not None:
                raise InputError(f"action {actions[bad].tolist()} for agent {self.ids[bad[0]][bad[1]]!r} is not finite")
            self._authorise_speed(command, driven)
        scripted = self.active & ~driven
        missing = scripted & self.external
        if np.count_nonzero(missing):
            b, i = np.argwhere(missing)[0]
            raise InputError(f"agent {self.ids[b][i]!r} has controller 'external' and needs an action every step")
        if np.count_nonzero(scripted):
            view = self.view()
            for controller, mask in self.controllers:
                rows = scripted & mask
                if np.count_nonzero(rows):
                    act = controller.act(view)
                    bad = rows & ~np.isfinite(act).all(axis=-1)
                    if np.count_nonzero(bad):  # NaN in the state would spread to every ship's sensing
                        b, i = np.argwhere(bad)[0]
                        who = getattr(controller, "path", None)  # a policy's checkpoint
                        raise InputError(
                            f"controller {controller.name!r}{f' ({who})' if who else ''} gave the non-finite command "
                            f"{act[b, i].tolist()} for ship {self.ids[b][i]!r}"
                        )
                    command = np.where(rows[..., None], act, command)
            learned = scripted & self.learned
            if np.count_nonzero(learned):  # §3.3.2 holds for trained policies too
                self._authorise_speed(command, learned)
        steered = (scripted & self.learned) if self.cfg.transit_autopilot else np.zeros(self.real.shape, bool)
        learning = self.cfg.transit_autopilot_learning
        if learning != "off":
            steered = steered | driven
            self.transit_teacher = np.full(self.real.shape, np.nan)
        if np.count_nonzero(steered):
            on_autopilot = self.transit.in_transit(steered, self.report.n_in_action_area, self.pos, self.target)
            if np.count_nonzero(on_autopilot):
                rudder = self.transit.rudder_deg(
                    self.heading, self.heading_error, self.sog_kn, self.max_rudder_deg, self.dt_s
                )
                if learning != "off":
                    self.transit_teacher = np.where(on_autopilot & driven, rudder, np.nan)
                    if learning == "teach":  # the learning ships keep their rudder
                        on_autopilot &= ~driven
                command[..., 0] = np.where(on_autopilot, rudder, command[..., 0])
        if self.authority is not None:  # after the transit autopilot: its route turns are bound too
            ships = self.active & (driven | (scripted & self.learned))
            own = ships & ~on_autopilot  # a rudder the ship's own action asked for: a change to it is charged
            command[..., 0] = self.authority.rudder_deg(command[..., 0], ships, own, self, self.transit.autopilot)
        self.command = command  # every change above was to an active ship's
        self.on_autopilot = on_autopilot

    def _authorise_speed(self, command: np.ndarray, ships: np.ndarray) -> None:
        authorise_speed(command, self.command, self.report, self.enc_state.encounter, self.cfg, ships)

    def _sense(self) -> None:
        """What every ship senses after the dynamics: position, velocity, radar, domain, land, encounters (the env's,
        and the course authority's), and the route point it steers for (``Sensing``, one compiled pass)."""
        self._sense_pass(self)
        if self.route.shape[2] > 1:
            self.route_idx, self.leg_start = route.advance(
                self.pos,
                self.route,
                self.route_idx,
                self.route_len,
                self.leg_start,
                self.in_sight,
                self.active,
                self.grid,
                self.chart_id,
                self.cfg.waypoint_acceptance_nm,
                self.cfg.route_sight_clearance_nm,
            )
            self._goal_geometry()  # the pass leaves it to be done here, after the route points passed
        if self.authority is not None:
            self.authority.update(self)

    def _events(self, was_active: np.ndarray, restarted: np.ndarray, driven: np.ndarray) -> StepResult:
        """Endings (collision, grounding, goal, step cap), the rewards (Eq. 18-23), the observations, and what the
        hooks make of arrivals and traffic."""
        hit_ship, grounded, reached, rewards = self._judge(self, was_active, driven)
        leaving = None
        if self.hooks.ts_placer is not None:
            leaving = was_active & ~self.is_own & ~hit_ship & ~grounded & (reached | events.traffic_done(self))
            reached &= ~leaving
        if self.hooks.goal_sampler is not None and reached.any():
            events.new_goals(self, reached)
            self._goal_geometry()
            reached = np.zeros_like(reached)
        terminated, truncated, ended, self.collided, self.active = events.settle(
            self.outcome, hit_ship, grounded, reached, was_active, self.active, restarted, self.steps, self.max_steps
        )
        obs = self.observations()  # the last observation of an ended ship still shows how it ended
        if self.cfg.episode_end == "own":  # the episode is the own ship's: the others stop with it
            own_ended = ended[np.arange(self.n_envs), self.own]
            self.active[own_ended] = False
        if leaving is not None:
            self.active &= ~leaving
            if events.traffic_enters(self):
                self._goal_geometry()
        self.prev_d_to_go = self.d_to_go.copy()
        return StepResult(obs, rewards, terminated, truncated, ended, restarted)

    def _goal_geometry(self) -> None:
        g = route.GoalGeometry.of(self.pos, self.heading, self.goal, self.route, self.route_idx)
        self.d_goal, self.d_target, self.d_to_go, self.heading_error = g.d_goal, g.d_target, g.d_to_go, g.heading_error

    # --- what agents and controllers see ----------------------------------------------------------------------------
    @property
    def target(self) -> np.ndarray:
        """(B, N, 2) nm: the route point each ship steers for."""
        return route.target_of(self.route, self.route_idx)

    def observations(self, contacts: bool | None = None) -> np.ndarray:
        """(B, N, n_lines + 5): Eq. 14-16's observation of every ship; with ``contacts`` (default ``cfg.contacts``)
        the radar contacts after it (``Observer``)."""
        return self.observer.observe(self, contacts)

    def layout(self, contacts: bool | None = None) -> Layout:
        """The layout a trained policy must fit to drive here (``Observer.layout``)."""
        return self.observer.layout(contacts)

    def view(self) -> ShipView:
        """What the controllers see (``Observer.view``)."""
        return self.observer.view(self)
