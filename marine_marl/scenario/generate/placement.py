"""Generated restricted waters and scenarios: training waters (§4.2, Fig. 7) and held-out evaluation sets (§4.4).

A generated chart is a square box with shores (a meandering coastline along one or two sides), islands (star-shaped
polygons) and channel walls (two roughly parallel shores around a narrow passage), mixed at random. Navigable water is
one connected polygon with no passage narrower than ``min_passage_nm``. Geometry is built with shapely once, when the
waters are generated; the simulator only sees the chart's segments.

Every draw is deterministic per (purpose, seed): ``SeedSequence([PURPOSES[purpose], seed])``. Training and evaluation
seeds therefore never give the same waters. Waters depend on the seed only, ships on the seed and the TS count, so an
evaluation set puts its 2-, 4- and 6-TS scenarios in the same waters (§4.4). ``place_ships`` puts the OS and its TSs in
any chart, generated or real; the purpose ``"benchmark"`` is the seed space of the chart-derived benchmark waters
(``maps/build_benchmark_waters.py``).

Example::

    import numpy as np
    from marine_marl.scenario.generate import eval_set, generate_scenario, sample_goal, write_scenario

    sc = generate_scenario(seed=3, n_ts=4, purpose="train")
    chart = sc.chart()                                   # the generated waters (sc.map is None)
    rng = np.random.default_rng(0)
    new_goal = sample_goal(chart, sc.own_ship.goal, rng)  # the next goal after the OS arrives (§4.2)
    write_scenario(sc, "out/train_3.yaml")               # YAML + out/train_3.geojson, for validate / plot
    bench = eval_set(50)                                 # 50 waters x (2, 4, 6) TSs, purpose "eval"
"""

from __future__ import annotations

import json
import math
import os
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Literal, NamedTuple

import numpy as np
import shapely
import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, field_validator, model_validator
from shapely import affinity
from shapely.geometry import box as shapely_box

from marine_marl.errors import MarineMarlError
from marine_marl.geo.chart import Chart
from marine_marl.geo.projection import LocalProjection
from marine_marl.scenario.schema import Origin, Scenario, Ship
from marine_marl.vessel.disturbances import Disturbances

Purpose = Literal["train", "eval", "benchmark"]
PURPOSES = {"train": 1, "eval": 2, "benchmark": 3}  # first word of the seed sequence: the seed spaces never meet
ENCOUNTERS = ("head_on", "crossing_give_way", "crossing_stand_on", "overtaking")  # from the OS's point of view
S_PER_H = 3600.0


class GenerationError(MarineMarlError):
    """The configuration left no way to place the waters or the ships within the allowed tries."""


def _ordered(r):
    if r[0] > r[1]:
        raise ValueError(f"give (low, high) with low <= high, got {r}")
    return r


Range = Annotated[tuple[float, float], AfterValidator(_ordered)]
IntRange = Annotated[tuple[int, int], AfterValidator(_ordered)]


class _Config(BaseModel):
    # frozen: configs are hashable, so charts and samplers can be cached per config
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class WatersConfig(_Config):
    """Generated restricted waters. Lengths in nm; ``(low, high)`` pairs are uniform ranges."""

    side_nm: float = Field(8.0, gt=1.0, le=50.0, description="Side of the square chart box, centred on the origin.")
    origin: tuple[float, float] = Field(
        (0.0, 0.0),
        description="(lat, lon) of the local plane, for GeoJSON output; "
        "open sea far from any coast, so never a real chart.",
    )
    shores_p: tuple[float, float, float] = Field((0.2, 0.45, 0.35), description="Probability of 0, 1, 2 shores.")
    shore_depth_nm: Range = Field((0.4, 1.6), description="How far a shore reaches in from its box edge.")
    shore_meander_nm: float = Field(0.35, ge=0.0, description="Amplitude of a coastline's meanders.")
    meander_wavelength_nm: Range = Field((0.8, 4.0), description="Wavelengths of the meanders.")
    channel_p: float = Field(0.5, ge=0.0, le=1.0, description="Probability of a pair of channel walls.")
    channel_width_nm: Range = Field((0.6, 1.5), description="Width of the passage between the walls.")
    channel_length_nm: Range = Field((1.5, 3.5), description="Length of the walls along the passage.")
    channel_wall_nm: Range = Field((0.3, 1.0), description="Thickness of a free-standing wall.")
    channel_closed_p: float = Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="Probability that the walls run out past the box, so the passage is the only way through.",
    )
    channel_meander_nm: float = Field(0.06, ge=0.0, description="Meander of the walls' faces (roughly parallel).")
    n_islands: IntRange = Field((2, 7), description="Number of islands.")
    island_radius_nm: Range = Field((0.15, 0.7), description="Mean radius of an island.")
    island_roughness: float = Field(
        0.3, ge=0.0, lt=1.0, description="Radial harmonics' amplitude, fraction of the radius (0 gives discs)."
    )
    min_passage_nm: float = Field(
        0.5,
        gt=0.0,
        description="Narrower water is closed off (morphological opening): no passage a ship could not use.",
    )
    land_fraction: Range = Field(
        (0.12, 0.6),
        description="Accepted share of the box that is land (restricted but navigable); other draws are retried.",
    )
    vertex_spacing_nm: float = Field(0.05, gt=0.0, description="Spacing of drawn coastline vertices.")
    simplify_nm: float = Field(0.005, ge=0.0, description="Simplification tolerance of the final water polygon.")
    max_tries: int = Field(100, ge=1, description="Draws before giving up.")


class GoalConfig(_Config):
    """Where a goal may go, relative to the ship that is to reach it (the "set scope" of §4.2)."""

    min_nm: float = Field(1.5, ge=0.0, description="Least straight distance from the ship.")
    max_nm: float = Field(4.0, gt=0.0, description="Greatest straight distance from the ship.")
    clearance_nm: float = Field(
        0.25,
        gt=0.0,
        description="Least distance from land or the chart edge: d_collision "
        "0.136 nm plus a margin, as for the verification charts.",
    )
    reach_clearance_nm: float = Field(
        0.2,
        gt=0.0,
        description="The ship must be able to reach the goal on a path keeping this far from land (> d_collision).",
    )
    batch: int = Field(64, ge=1, description="Candidates drawn at once.")
    rounds: int = Field(20, ge=1, description="Batches before falling back to the nearest point in scope.")

    @model_validator(mode="after")
    def _check(self):
        if self.min_nm >= self.max_nm:
            raise ValueError("min_nm must be below max_nm")
        if self.reach_clearance_nm > self.clearance_nm:
            raise ValueError("reach_clearance_nm must not exceed clearance_nm")
        return self


class GeneratorConfig(_Config):
    """Ships in generated waters. Speeds in kn, lengths in nm, angles in degrees, times in s."""

    waters: WatersConfig = Field(default_factory=WatersConfig)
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
        from marine_marl.controllers import controller_problem

        problems = [p for p in map(controller_problem, v) if p]
        if problems or not v or min(v.values()) < 0 or sum(v.values()) <= 0:
            raise ValueError("; ".join(problems) or "ts_controllers: give positive weights")
        return v


# --- small helpers ---------------------------------------------------------------------------------------------------
def _rngs(seed: int, purpose: str) -> tuple[np.random.Generator, np.random.Generator]:
    """Independent streams for the waters and the ships of one (purpose, seed)."""
    if purpose not in PURPOSES:
        raise ValueError(f"purpose must be one of {', '.join(PURPOSES)}, got {purpose!r}")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    waters, ships = np.random.SeedSequence([PURPOSES[purpose], int(seed)]).spawn(2)
    return np.random.default_rng(waters), np.random.default_rng(ships)


def _uniform(rng, r) -> float:
    return float(rng.uniform(r[0], r[1]))


def _chart_cache(chart: Chart, key, make):
    """A value derived from a chart, built once and kept on it (as Chart.segment_grid does)."""
    cache = chart.__dict__.setdefault("_generate_cache", {})
    if key not in cache:
        cache[key] = make()
    return cache[key]


def _eroded(chart: Chart, r: float):
    """Points at least ``r`` nm from land or the chart edge (water eroded by r), prepared for fast queries."""

    def make():
        g = chart.water.buffer(-r)
        shapely.prepare(g)
        return g

    return _chart_cache(chart, ("eroded", round(r, 9)), make)


def _unit(psi: float) -> np.ndarray:
    """Unit vector (east, north) of a compass course in radians."""
    return np.array([math.sin(psi), math.cos(psi)])


# --- waters ----------------------------------------------------------------------------------------------------------
def _meander(rng, u: np.ndarray, amp: float, wavelengths) -> np.ndarray:
    """A smooth random offset along u: three sinusoids whose amplitudes sum to ``amp``."""
    w = rng.dirichlet(np.ones(3)) * amp
    lam = rng.uniform(*wavelengths, size=3)
    phase = rng.uniform(0.0, 2.0 * np.pi, size=3)
    return (w[:, None] * np.sin(2.0 * np.pi * u[None, :] / lam[:, None] + phase[:, None])).sum(axis=0)


def _shore(rng, side: int, cfg: WatersConfig):
    """Land along one box edge (0 south, 1 east, 2 north, 3 west) up to a meandering coastline."""
    h, far = cfg.side_nm / 2.0, cfg.side_nm  # `far`: land runs out past the box, which clips it
    depth = _uniform(rng, cfg.shore_depth_nm)
    x = np.arange(-far, far + cfg.vertex_spacing_nm, cfg.vertex_spacing_nm)
    y = -h + depth + _meander(rng, x, min(cfg.shore_meander_nm, 0.8 * depth), cfg.meander_wavelength_nm)
    land = shapely.Polygon(np.vstack([np.column_stack([x, y]), [[far, -far], [-far, -far]]]))
    return affinity.rotate(land, 90.0 * side, origin=(0.0, 0.0))


def _channel(rng, cfg: WatersConfig, closed: bool) -> list:
    """Two roughly parallel walls around a passage, at a random place and direction near the box's middle."""
    h = cfg.side_nm / 2.0
    width, length = _uniform(rng, cfg.channel_width_nm), _uniform(rng, cfg.channel_length_nm)
    u = np.arange(-length / 2.0, length / 2.0 + 1e-9, cfg.vertex_spacing_nm)
    walls = []
    for sign in (1.0, -1.0):
        face = width / 2.0 + _meander(rng, u, cfg.channel_meander_nm, cfg.meander_wavelength_nm)
        back = np.full_like(u, 2.0 * cfg.side_nm) if closed else face + _uniform(rng, cfg.channel_wall_nm)
        ring = np.vstack([np.column_stack([u, sign * face]), np.column_stack([u, sign * back])[::-1]])
        walls.append(shapely.Polygon(ring))
    angle = float(rng.uniform(0.0, 180.0))
    cx, cy = rng.uniform(-h / 2.0, h / 2.0, size=2)
    return [affinity.translate(affinity.rotate(w, angle, origin=(0.0, 0.0)), cx, cy) for w in walls]


def _island(rng, cfg: WatersConfig):
    """A star-shaped island: a circle whose radius varies with bearing by three random harmonics."""
    h = cfg.side_nm / 2.0
    radius = _uniform(rng, cfg.island_radius_nm)
    n = max(16, int(2.0 * np.pi * radius / cfg.vertex_spacing_nm))
    theta = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    k = np.arange(1, 4)
    amp = rng.uniform(0.0, cfg.island_roughness, size=3) / k
    phase = rng.uniform(0.0, 2.0 * np.pi, size=3)
    r = radius * (1.0 + (amp[:, None] * np.cos(k[:, None] * theta + phase[:, None])).sum(axis=0))
    r = np.maximum(r, 0.4 * radius)  # stays star-shaped about its centre, hence a simple polygon
    cx, cy = rng.uniform(-h, h, size=2)
    return shapely.Polygon(np.column_stack([cx + r * np.sin(theta), cy + r * np.cos(theta)]))


def _largest(geom):
    parts = [p for p in shapely.get_parts(geom) if isinstance(p, shapely.Polygon) and not p.is_empty]
    return max(parts, key=lambda p: p.area) if parts else shapely.Polygon()


@lru_cache(maxsize=64)
def _waters(seed: int, purpose: str, cfg: WatersConfig) -> tuple[Chart, str]:
    rng, _ = _rngs(seed, purpose)
    h = cfg.side_nm / 2.0
    box = shapely_box(-h, -h, h, h)
    for _ in range(cfg.max_tries):
        land, kinds = [], []
        n_shores = int(rng.choice(3, p=np.asarray(cfg.shores_p) / sum(cfg.shores_p)))
        for side in rng.choice(4, size=n_shores, replace=False):
            land.append(_shore(rng, int(side), cfg))
        if n_shores:
            kinds.append(f"{n_shores} shore{'s' * (n_shores > 1)}")
        if rng.random() < cfg.channel_p:
            closed = bool(rng.random() < cfg.channel_closed_p)
            land += _channel(rng, cfg, closed)
            kinds.append("closed channel" if closed else "channel walls")
        n_islands = int(rng.integers(cfg.n_islands[0], cfg.n_islands[1] + 1))
        land += [_island(rng, cfg) for _ in range(n_islands)]
        kinds.append(f"{n_islands} islands")

        water = box.difference(shapely.union_all(land))
        r = cfg.min_passage_nm / 2.0
        water = water.buffer(-r).buffer(r).intersection(box)  # opening: close passages narrower than 2r
        water = _largest(shapely.make_valid(_largest(water).simplify(cfg.simplify_nm)))  # one connected body
        lo, hi = cfg.land_fraction
        if not water.is_empty and lo <= 1.0 - water.area / box.area <= hi:
            chart = Chart(
                name=f"generated_{purpose}_{seed}", water=water, box=box, projection=LocalProjection(*cfg.origin)
            )
            return chart, ", ".join(kinds)
    raise GenerationError(
        f"no waters with a land fraction in {cfg.land_fraction} after {cfg.max_tries} draws ({purpose} seed {seed})"
    )


def generate_waters(seed: int, purpose: Purpose = "train", cfg: WatersConfig | None = None) -> Chart:
    """The generated chart of (purpose, seed); the same object for repeated calls (cached), so environments that
    share waters share one segment grid."""
    return _waters(int(seed), purpose, cfg or WatersConfig())[0]


# --- goals and routes ------------------------------------------------------------------------------------------------
class GoalSampler:
    """Draws goals in the set scope of a ship: in water, ``clearance_nm`` from land, ``min_nm``..``max_nm`` away and
    reachable. Reachable means in the same connected part of the water eroded by ``reach_clearance_nm``: exactly the
    positions a ship keeping that clearance can get to from where it is."""

    def __init__(self, chart: Chart, cfg: GoalConfig | None = None):
        self.chart, self.cfg = chart, cfg or GoalConfig()
        self.zone = _eroded(chart, self.cfg.clearance_nm)
        self.parts = sorted(shapely.get_parts(_eroded(chart, self.cfg.reach_clearance_nm)), key=lambda p: -p.area)
        for p in self.parts:
            shapely.prepare(p)
        if not self.parts or self.zone.is_empty:
            raise GenerationError(f"chart {chart.name}: no water with {self.cfg.clearance_nm} nm clearance")
        self._fallback: dict[int, np.ndarray] = {}

    def part_of(self, pos) -> int:
        """Index of the reachable part holding ``pos`` (the nearest part if pos is closer to land than that)."""
        x, y = float(pos[0]), float(pos[1])
        for i, p in enumerate(self.parts):
            if shapely.contains_xy(p, x, y):
                return i
        return int(np.argmin(shapely.distance(self.parts, shapely.Point(x, y))))

    def _valid(self, pts: np.ndarray, part: int) -> np.ndarray:
        ok = shapely.contains_xy(self.zone, pts[:, 0], pts[:, 1])
        ok &= shapely.contains_xy(self.parts[part], pts[:, 0], pts[:, 1])
        if ok.any():  # exact check: the buffer's polygonal arcs are off by about a metre
            ok[ok] = self.chart.distance_to_land(pts[ok, 0], pts[ok, 1]) > self.cfg.clearance_nm
        return ok

    def candidates(self, pos, rng: np.random.Generator) -> np.ndarray:
        """(k, 2) goals in scope drawn in one batch, k from 0 to ``batch``: uniform over the annulus, then filtered."""
        c, pos = self.cfg, np.asarray(pos, dtype=float)
        r = np.sqrt(rng.uniform(c.min_nm**2, c.max_nm**2, size=c.batch))
        th = rng.uniform(0.0, 2.0 * np.pi, size=c.batch)
        pts = pos + np.column_stack([r * np.sin(th), r * np.cos(th)])
        return pts[self._valid(pts, self.part_of(pos))]

    def sample(self, pos, rng: np.random.Generator) -> tuple[float, float]:
        """A new goal for a ship at ``pos``; where the scope holds none, the valid point nearest to it."""
        for _ in range(self.cfg.rounds):
            c = self.candidates(pos, rng)
            if len(c):
                return float(c[0, 0]), float(c[0, 1])
        pts = self._fallback_points(self.part_of(pos))
        d = np.hypot(*(pts - np.asarray(pos, float)).T)
        return tuple(map(float, pts[np.argmin(np.abs(d - np.clip(d, self.cfg.min_nm, self.cfg.max_nm)))]))

    def random_point(self, rng: np.random.Generator, part: int = 0, tries: int = 200) -> np.ndarray | None:
        """A uniform point of a part (default the largest) with the goal clearance, or None."""
        x0, y0, x1, y1 = self.parts[part].bounds
        for _ in range(tries):
            pts = rng.uniform((x0, y0), (x1, y1), size=(self.cfg.batch, 2))
            ok = self._valid(pts, part)
            if ok.any():
                return pts[np.argmax(ok)]
        return None

    def _fallback_points(self, part: int, cell_nm: float = 0.1) -> np.ndarray:
        """Valid goals of a part on a grid, built once per part (used only when the scope holds none)."""
        if part not in self._fallback:
            x0, y0, x1, y1 = self.chart.bounds
            gx, gy = np.meshgrid(np.arange(x0, x1, cell_nm), np.arange(y0, y1, cell_nm))
            grid = np.column_stack([gx.ravel(), gy.ravel()])
            self._fallback[part] = grid[self._valid(grid, part)]
        if not len(self._fallback[part]):
            raise GenerationError(f"chart {self.chart.name}: no goal reachable from this position")
        return self._fallback[part]


def goal_sampler(chart: Chart, cfg: GoalConfig | None = None) -> GoalSampler:
    """The chart's sampler for ``cfg``, built once and kept on the chart."""
    cfg = cfg or GoalConfig()
    return _chart_cache(chart, ("goal_sampler", cfg), lambda: GoalSampler(chart, cfg))


def sample_goal(chart: Chart, pos_nm, rng: np.random.Generator, cfg: GoalConfig | None = None) -> tuple[float, float]:
    """A random goal in the set scope of a ship at ``pos_nm`` (§4.2): what the training environment draws when the OS
    reaches its goal. About a millisecond after the first call on a chart."""
    return goal_sampler(chart, cfg).sample(pos_nm, rng)


def _dilate8(m: np.ndarray) -> np.ndarray:
    p = np.pad(m, 1)
    out = np.zeros_like(m)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            out |= p[dy : dy + m.shape[0], dx : dx + m.shape[1]]
    return out


def water_route(chart: Chart, a, b, clearance_nm: float = 0.2, cell_nm: float = 0.05) -> np.ndarray | None:
    """A short route a -> b through water, (k, 2) nm, or None when b cannot be reached.

    The straight line when it keeps ``clearance_nm`` from land; otherwise a breadth-first search over grid cells at
    least ``clearance_nm - cell_nm`` from land (a cell less, so that a passage the exact clearance allows is never
    lost between grid points), then shortened by cutting corners where the shorter line keeps that clearance.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if chart.segment_clearance(a, b) >= clearance_nm:
        return np.array([a, b])
    relaxed = _eroded(chart, clearance_nm - cell_nm)
    x0, y0, x1, y1 = chart.bounds

    def make_grid():
        xs, ys = np.arange(x0 + cell_nm / 2, x1, cell_nm), np.arange(y0 + cell_nm / 2, y1, cell_nm)
        gx, gy = np.meshgrid(xs, ys)
        return xs, ys, shapely.contains_xy(relaxed, gx, gy)

    xs, ys, free = _chart_cache(chart, ("route_grid", round(clearance_nm, 9), cell_nm), make_grid)

    def cell(p):  # (row, column) of the grid cell holding p
        return (
            int(np.clip((p[1] - y0) // cell_nm, 0, len(ys) - 1)),
            int(np.clip((p[0] - x0) // cell_nm, 0, len(xs) - 1)),
        )

    ia, ib = cell(a), cell(b)
    if not (free[ia] and free[ib]):
        return None
    dist = np.full(free.shape, -1, dtype=np.int32)
    dist[ia] = 0
    front, k = np.zeros_like(free), 0
    front[ia] = True
    while dist[ib] < 0:  # wavefront from a, all cells of one step at once
        k += 1
        front = _dilate8(front) & free & (dist < 0)
        if not front.any():
            return None
        dist[front] = k
    # walk back from b, each step to a neighbour one closer, the one nearest a as the tie-break
    path, (i, j) = [b], ib
    while dist[i, j] > 0:
        nb = [
            (i + di, j + dj)
            for di in (-1, 0, 1)
            for dj in (-1, 0, 1)
            if 0 <= i + di < free.shape[0] and 0 <= j + dj < free.shape[1] and dist[i + di, j + dj] == dist[i, j] - 1
        ]
        i, j = min(nb, key=lambda c: (xs[c[1]] - a[0]) ** 2 + (ys[c[0]] - a[1]) ** 2)
        path.append(np.array([xs[j], ys[i]]))
    path[-1] = a
    pts = np.array(path[::-1])
    # string pulling: from each kept point, jump to the farthest point still in sight
    out, i = [pts[0]], 0
    while i < len(pts) - 1:
        rest = pts[i + 1 :]
        lines = shapely.linestrings(np.stack([np.broadcast_to(pts[i], rest.shape), rest], axis=1))
        seen = np.flatnonzero(shapely.covers(relaxed, lines))
        i = i + 1 + (int(seen[-1]) if len(seen) else 0)
        out.append(pts[i])
    return np.array(out)


# --- ships -----------------------------------------------------------------------------------------------------------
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
    cross = math.radians(_uniform(rng, cfg.crossing_angle_deg))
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
        s = _uniform(rng, cfg.encounter_along) * total
        meet, os_course = _along(route, s)
        hi = cfg.ts_speed_kn[1]
        if encounter == "overtaking":  # the OS must be able to catch it
            hi = min(hi, cfg.overtaken_speed_ratio * cfg.os_speed_kn)
        speed = round(float(rng.uniform(cfg.ts_speed_kn[0], max(hi, cfg.ts_speed_kn[0]))), 2)
        u = _unit(_ts_course(rng, encounter, os_course, cfg))
        # start where the TS, sailing straight, reaches the meeting point when the OS does
        start = np.round(meet - u * speed * s / cfg.os_speed_kn, 4)
        goal = np.round(meet + u * _uniform(rng, cfg.ts_beyond_nm), 4)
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
    _, rng = _rngs(seed, purpose)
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


def generate_scenario(seed: int, n_ts: int, purpose: Purpose = "train", cfg: GeneratorConfig | None = None) -> Scenario:
    """A scenario in the generated waters of (purpose, seed): the OS (``os``, external, 14 kn) and ``n_ts`` TSs
    (``ts1``..) that meet it on its route head-on, crossing from either side or being overtaken (``place_ships``).

    The chart is attached to the scenario (``scenario.chart()``; ``map`` stays None): use ``write_scenario`` to get
    files.
    """
    cfg = cfg or GeneratorConfig()
    if n_ts < 0:
        raise ValueError(f"n_ts must be >= 0, got {n_ts}")
    chart, kinds = _waters(int(seed), purpose, cfg.waters)
    return scenario_in(
        chart,
        cfg.waters.origin,
        seed,
        n_ts,
        purpose,
        cfg,
        name=f"gen_{purpose}_{seed}_ts{n_ts}",
        about=f"Generated restricted waters ({purpose} seed {seed}: {kinds}",
    )


def scenario_in(
    chart: Chart,
    origin: tuple[float, float],
    seed: int,
    n_ts: int,
    purpose: Purpose = "train",
    cfg: GeneratorConfig | None = None,
    name: str | None = None,
    about: str | None = None,
) -> Scenario:
    """A scenario in ``chart`` (its local plane at ``origin`` = (lat, lon)) with the ships ``place_ships`` draws for
    (purpose, seed), the chart attached; ``about`` opens the description."""
    cfg = cfg or GeneratorConfig()
    name = name or f"{chart.name}_{purpose}_{seed}_ts{n_ts}"
    about = about or f"Chart {chart.name} ({purpose} seed {seed}"
    ships, encounters = place_ships(chart, seed, n_ts, purpose, cfg)
    own = ships[0]
    blocked = "" if chart.segment_clear(own.start, own.goal) else ", straight route blocked"
    sc = Scenario(
        name=name,
        description=f"{about}{blocked}); {n_ts} TSs: {', '.join(encounters) or 'none'}",
        origin=Origin(lat=origin[0], lon=origin[1]),
        disturbances=Disturbances.table2() if cfg.weather else Disturbances(),
        ships=ships,
    )
    sc._chart = chart
    return sc


def eval_set(n_waters: int, ts_counts=(2, 4, 6), seed0: int = 0, cfg: GeneratorConfig | None = None) -> list[Scenario]:
    """The held-out benchmark of §4.4: ``n_waters`` evaluation waters (seeds seed0..), each with one scenario per TS
    count, in that order; a scenario's waters are shared (one Chart) across its TS counts."""
    return [generate_scenario(seed0 + i, n, "eval", cfg) for i in range(n_waters) for n in ts_counts]


# --- files -----------------------------------------------------------------------------------------------------------
def chart_geojson(chart: Chart, overhang_nm: float = 0.1) -> dict:
    """The chart as a GeoJSON FeatureCollection in the format of maps/README.md: land as level-1 polygons.

    Land is written reaching ``overhang_nm`` past the box, so that the loader's box (the lon/lat bbox, re-projected)
    cuts it cleanly instead of leaving slivers of water along the edge.
    """
    proj = chart.projection

    def to_lonlat(xy):
        lon, lat = proj.to_lonlat(xy[:, 0], xy[:, 1])
        return np.round(np.column_stack([lon, lat]), 6)

    land = chart.box.buffer(overhang_nm, join_style="mitre").difference(chart.water)
    props = {
        "kind": "land",
        "level": 1,
        "source": f"generated by marine_marl.scenario.generate ({chart.name})",
        "licence": "MIT",
    }
    features = []
    for poly in shapely.get_parts(land):
        fixed = shapely.get_parts(shapely.make_valid(shapely.transform(poly, to_lonlat)))
        fixed = [p for p in fixed if isinstance(p, shapely.Polygon)]  # rounding may leave a stray point or line
        for p in shapely.orient_polygons(fixed):
            features.append({"type": "Feature", "properties": props, "geometry": shapely.geometry.mapping(p)})
    lon, lat = proj.to_lonlat(*shapely.get_coordinates(chart.box).T)
    bbox = [round(float(v), 6) for v in (lon.min(), lat.min(), lon.max(), lat.max())]
    return {"type": "FeatureCollection", "name": chart.name, "bbox": bbox, "features": features}


def write_scenario(scenario: Scenario, path: str | Path, chart_file: str | Path | None = None) -> Path:
    """Write ``scenario`` to ``path`` (YAML) and its chart beside it (same name, ``.geojson``), so that it loads with
    ``load_scenario`` and works with ``marine-marl scenario validate`` and ``plot``. Returns the YAML path.

    With ``chart_file`` (an existing GeoJSON chart, e.g. a benchmark water in ``maps/``) no chart is written: the YAML's
    ``map`` refers to that file, relative to the YAML's folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if chart_file is None:
        geo = path.with_suffix(".geojson")
        geo.write_text(json.dumps(chart_geojson(scenario.chart()), separators=(",", ":")))
        map_ref = geo.name
    else:
        map_ref = Path(os.path.relpath(Path(chart_file).resolve(), path.parent.resolve())).as_posix()
    doc = scenario.model_dump(mode="json", exclude_defaults=True)
    doc["map"] = map_ref
    doc["origin"] = scenario.origin.model_dump()
    doc["ships"] = [{**s, "controller": scenario.ships[i].controller} for i, s in enumerate(doc["ships"])]
    order = ["name", "description", "map", "origin"]
    doc = {k: doc[k] for k in order if k in doc} | {k: v for k, v in doc.items() if k not in order}
    header = f"# Generated by marine_marl.scenario.generate: {scenario.chart().name}. Not a verification chart.\n"
    path.write_text(header + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=120))
    return path
