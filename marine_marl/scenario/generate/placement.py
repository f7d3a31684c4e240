"""Ships in a chart, generated or real: the OS with a reachable goal and its route, and TSs that meet it on that route
head-on, crossing from either side or being overtaken (§4.2); ``meet_again`` draws a TS as traffic."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import shapely
from pydantic import Field, field_validator

from marine_marl.controllers import controller_problem
from marine_marl.geo.chart import Chart
from marine_marl.geo.route_search import water_route
from marine_marl.scenario.generate.base import FrozenConfig, GenerationError, Purpose, Range, seed_streams, uniform
from marine_marl.scenario.generate.goals import GoalConfig, goal_sampler
from marine_marl.scenario.generate.waters import WatersConfig
from marine_marl.scenario.schema import Scenario, Ship

ENCOUNTERS = ("head_on", "crossing_give_way", "crossing_stand_on", "overtaking")  # from the OS's point of view
S_PER_H = 3600.0


class GeneratorConfig(FrozenConfig):
    """Ships in generated waters. Speeds in kn, lengths in nm, angles in degrees, times in s."""

    waters: WatersConfig = Field(default_factory=WatersConfig, description="The generated restricted waters (Fig. 7).")
    os_goal: GoalConfig = Field(GoalConfig(min_nm=2.0, max_nm=5.0), description="The OS's start-to-goal distance.")
    os_speed_kn: float = Field(14.0, gt=0.0, description="The OS's speed outside the action area (§3.3.2).")
    blocked_route_p: float = Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="Probability of preferring a goal whose straight line from the start crosses land.",
    )
    ts_speed_kn: Range = Field((2.0, 10.0), description="TS speeds.")
    ts_controllers: dict[str, float] = Field(
        {"constant": 1.0}, description="TS controller mix: name -> weight (e.g. constant and colregs)."
    )
    encounters: dict[str, float] = Field({e: 1.0 for e in ENCOUNTERS}, description="Encounter mix: name -> weight.")
    encounter_along: Range = Field(
        (0.3, 0.9), description="Where the TS meets the OS, as a fraction of the length of the OS's route."
    )
    course_jitter_deg: float = Field(10.0, ge=0.0, description="Spread of head-on and overtaking courses.")
    crossing_angle_deg: Range = Field((45.0, 135.0), description="Course difference of crossing TSs.")
    overtaken_speed_ratio: float = Field(
        0.6, gt=0.0, lt=1.0, description="A TS the OS overtakes is at most this fraction of the OS's speed."
    )
    ts_beyond_nm: Range = Field((1.0, 3.0), description="How far a TS's goal lies past the meeting point.")
    ts_route_clearance_nm: float = Field(
        0.25, gt=0.0, description="Least clearance of a TS's straight route (a constant TS goes straight)."
    )
    start_separation: float = Field(
        3.0,
        gt=1.0,
        description="Ships start, and stay for clear_start_s, more than this many collision distances apart.",
    )
    clear_start_s: float = Field(
        60.0,
        ge=0.0,
        description="Sailing straight at their start speeds, no two ships come within start_separation in this time.",
    )
    weather: bool = Field(False, description="Table 2 wind and waves; off: training is in still water (§4.1).")
    route_cell_nm: float = Field(0.05, gt=0.0, description="Grid cell of the OS's route search.")
    os_waypoints: bool = Field(
        False,
        description="The OS is given its route's turning points as waypoints, a voyage "
        "plan to follow to its goal; off: the goal alone (§4.2).",
    )
    max_tries: int = Field(50, ge=1, description="OS placements before giving up.")
    ts_tries: int = Field(200, ge=1, description="Draws per TS before a new OS placement.")
    traffic_tries: int = Field(
        10,
        ge=1,
        description="Draws per TS entering as traffic (``meet_again``); when all fail "
        "it stays offstage and tries again at its next arrival.",
    )

    @field_validator("encounters")
    @classmethod
    def _known_encounters(cls, v):
        unknown = sorted(set(v) - set(ENCOUNTERS))
        if unknown or not v or min(v.values()) < 0 or sum(v.values()) <= 0:
            raise ValueError(f"encounters: positive weights over {', '.join(ENCOUNTERS)}; unknown: {unknown}")
        return v

    @field_validator("ts_controllers")
    @classmethod
    def _known_controllers(cls, v):
        problems = [p.problem for p in map(controller_problem, v) if p]
        if problems or not v or min(v.values()) < 0 or sum(v.values()) <= 0:
            raise ValueError("; ".join(problems) or "ts_controllers: give positive weights")
        return v


def _unit(psi: float) -> np.ndarray:
    """Unit vector (east, north) of a compass course in radians."""
    return np.array([math.sin(psi), math.cos(psi)])


def _along(route: np.ndarray, s: float) -> tuple[np.ndarray, float]:
    """The point at arc length s along a polyline, and the compass course (rad) of its leg there."""
    legs = np.diff(route, axis=0)
    lengths = np.hypot(legs[:, 0], legs[:, 1])
    k = int(min(np.searchsorted(np.cumsum(lengths), s), len(legs) - 1))
    t = (s - lengths[:k].sum()) / lengths[k]
    return route[k] + t * legs[k], math.atan2(legs[k, 0], legs[k, 1])


def _min_separation(p0: np.ndarray, v0: np.ndarray, ps: np.ndarray, vs: np.ndarray, horizon_h: float) -> float:
    """Least distance (nm) between a ship at p0 with velocity v0 (nm/h) and ships ps, vs, sailing straight for the
    horizon."""
    dp, dv = ps - p0, vs - v0
    vv = (dv**2).sum(axis=1)
    t = np.clip(-(dp * dv).sum(axis=1) / np.where(vv > 0, vv, 1.0), 0.0, horizon_h)
    return float(np.hypot(*(dp + dv * t[:, None]).T).min())


def _ts_course(rng, encounter: str, os_course: float, cfg: GeneratorConfig) -> float:
    """The TS's compass course (rad) for an encounter with the OS sailing ``os_course``."""
    jitter = math.radians(rng.uniform(-cfg.course_jitter_deg, cfg.course_jitter_deg))
    cross = math.radians(uniform(rng, cfg.crossing_angle_deg))
    delta = {
        "head_on": math.pi + jitter,
        "overtaking": jitter,
        "crossing_give_way": -cross,  # from the OS's starboard side, heading across to port
        "crossing_stand_on": cross,
    }[encounter]
    return os_course + delta


def _place_ts(rng, chart: Chart, route: np.ndarray, placed: list, cfg: GeneratorConfig, d_sep: float, tries: int):
    """Draw a TS that meets the OS on its route: (start, goal, speed, encounter), or None after ``tries``."""
    lengths = np.hypot(*np.diff(route, axis=0).T)
    total = float(lengths.sum())
    names, w = list(cfg.encounters), np.array(list(cfg.encounters.values()), float)
    ps = np.array([p for p, _ in placed])
    vs = np.array([v for _, v in placed])
    for _ in range(tries):
        encounter = names[rng.choice(len(names), p=w / w.sum())]
        s = uniform(rng, cfg.encounter_along) * total
        meet, os_course = _along(route, s)
        hi = cfg.ts_speed_kn[1]
        if encounter == "overtaking":  # the OS must be able to catch it
            hi = min(hi, cfg.overtaken_speed_ratio * cfg.os_speed_kn)
        speed = round(float(rng.uniform(cfg.ts_speed_kn[0], max(hi, cfg.ts_speed_kn[0]))), 2)
        u = _unit(_ts_course(rng, encounter, os_course, cfg))
        # start where the TS, sailing straight, reaches the meeting point when the OS does
        start = np.round(meet - u * speed * s / cfg.os_speed_kn, 4)
        goal = np.round(meet + u * uniform(rng, cfg.ts_beyond_nm), 4)
        if chart.segment_clearance(start, goal) <= cfg.ts_route_clearance_nm:
            continue
        if _min_separation(start, u * speed, ps, vs, cfg.clear_start_s / S_PER_H) <= d_sep:
            continue
        return start, goal, speed, encounter
    return None


def _os_placement(rng, chart: Chart, cfg: GeneratorConfig):
    """Start, goal and route of the OS: start in the largest body of water, goal in scope and reachable."""
    sampler = goal_sampler(chart, cfg.os_goal)
    start = sampler.random_point(rng, part=0)
    if start is None:
        return None
    start = np.round(start, 4)
    goals = np.round(sampler.candidates(start, rng), 4)
    goals = goals[chart.distance_to_land(goals[:, 0], goals[:, 1]) > cfg.os_goal.clearance_nm] if len(goals) else goals
    if not len(goals) or chart.distance_to_land(*start) <= cfg.os_goal.clearance_nm:
        return None
    if rng.random() < cfg.blocked_route_p:  # prefer a goal hidden behind land: the point of restricted waters
        lines = shapely.linestrings(np.stack([np.broadcast_to(start, goals.shape), goals], axis=1))
        blocked = ~shapely.covers(chart.water, lines)
        if blocked.any():
            goals = goals[blocked]
    goal = goals[0]
    route = water_route(chart, start, goal, cfg.os_goal.reach_clearance_nm, cfg.route_cell_nm)
    return None if route is None else (start, goal, route)


class Placement(NamedTuple):
    """Ships placed by ``place_ships``: the OS first, then ``ts1``..; one encounter name per TS."""

    ships: list[Ship]
    encounters: list[str]


def place_ships(
    chart: Chart,
    seed: int,
    n_ts: int,
    purpose: Purpose = "train",
    cfg: GeneratorConfig | None = None,
    os_controller: str = "external",
) -> Placement:
    """The OS (``os``, ``cfg.os_speed_kn``) and ``n_ts`` TSs (``ts1``..) in ``chart``, drawn from the ships' stream of
    (purpose, seed). The OS's goal is in scope and reachable with ``cfg.os_goal.reach_clearance_nm``; each TS meets the
    OS on its route head-on, crossing from either side or being overtaken, with a straight route clear of land, and
    starts clear of the other ships. The same (chart, purpose, seed) gives the same OS, and the same first TSs, for any
    ``n_ts`` unless a TS could not be placed and the OS was placed again."""
    cfg = cfg or GeneratorConfig()
    if n_ts < 0:
        raise ValueError(f"n_ts must be >= 0, got {n_ts}")
    _, rng = seed_streams(seed, purpose)
    d_sep = _start_separation_nm(cfg)
    controllers, cw = list(cfg.ts_controllers), np.array(list(cfg.ts_controllers.values()), float)
    for _ in range(cfg.max_tries):
        placed_os = _os_placement(rng, chart, cfg)
        if placed_os is None:
            continue
        start, goal, route = placed_os
        os_course = math.atan2(*(route[1] - route[0]))
        placed = [(start, _unit(os_course) * cfg.os_speed_kn)]  # positions (nm) and velocities (nm/h)
        waypoints = [tuple(np.round(p, 4)) for p in route[1:-1]] if cfg.os_waypoints else []
        ships = [
            Ship(
                id="os",
                role="own",
                start=tuple(start),
                goal=tuple(goal),
                waypoints=waypoints,
                waypoints_in_sight=bool(waypoints),
                speed_kn=cfg.os_speed_kn,
                heading_deg=round(math.degrees(os_course) % 360.0, 2),
                controller=os_controller,
            )
        ]
        encounters = []
        for k in range(n_ts):
            ts = _place_ts(rng, chart, route, placed, cfg, d_sep, cfg.ts_tries)
            if ts is None:
                break
            ts_start, ts_goal, speed, encounter = ts
            course = math.atan2(*(ts_goal - ts_start))
            placed.append((ts_start, _unit(course) * speed))
            encounters.append(encounter)
            controller = controllers[rng.choice(len(controllers), p=cw / cw.sum())]
            ships.append(
                Ship(
                    id=f"ts{k + 1}",
                    role="target",
                    start=tuple(ts_start),
                    goal=tuple(ts_goal),
                    heading_deg=round(math.degrees(course) % 360.0, 2),
                    speed_kn=speed,
                    controller=controller,
                )
            )
        if len(ships) == n_ts + 1:
            return Placement(ships, encounters)
    raise GenerationError(f"could not place the OS and {n_ts} TSs in {chart.name} after {cfg.max_tries} tries")


def meet_again(
    chart: Chart, rng, own_pos, own_course: float, ahead_nm: float, others: list, cfg: GeneratorConfig | None = None
):
    """A new TS track (start, goal, speed_kn) on a collision course with the OS's present motion: it meets the OS on
    the line ``ahead_nm`` long down its course ``own_course`` (rad) from ``own_pos``, drawn as ``place_ships`` draws
    a TS on the route and clear of ``others``, [(position nm, velocity nm/h)]. None when ``ahead_nm`` is under
    ``cfg.os_goal.min_nm`` or no track was found. The training waters' traffic (``TrainingWatersConfig.ts_arrival_s``):
    met wherever the OS heads, so bearing away early does not avoid it."""
    cfg = cfg or GeneratorConfig()
    if ahead_nm < cfg.os_goal.min_nm or not others:
        return None
    route = np.array([own_pos, own_pos + _unit(own_course) * ahead_nm], np.float64)
    ts = _place_ts(rng, chart, route, others, cfg, _start_separation_nm(cfg), cfg.traffic_tries)
    return None if ts is None else ts[:3]


def _start_separation_nm(cfg: GeneratorConfig) -> float:
    return cfg.start_separation * Scenario.model_fields["collision_distance_nm"].default
