"""Goals in the set scope of a ship (§4.2): in water, clear of land, within a distance band and reachable."""

from __future__ import annotations

import numpy as np
import shapely
from pydantic import Field, model_validator

from marine_marl.geo.chart import Chart
from marine_marl.scenario.generate.base import FrozenConfig, GenerationError


class GoalConfig(FrozenConfig):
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


class GoalSampler:
    """Draws goals in the set scope of a ship: in water, ``clearance_nm`` from land, ``min_nm``..``max_nm`` away and
    reachable. Reachable means in the same connected part of the water eroded by ``reach_clearance_nm``: exactly the
    positions a ship keeping that clearance can get to from where it is."""

    def __init__(self, chart: Chart, cfg: GoalConfig | None = None):
        self.chart, self.cfg = chart, cfg or GoalConfig()
        self.zone = chart.eroded(self.cfg.clearance_nm)
        self.parts = sorted(shapely.get_parts(chart.eroded(self.cfg.reach_clearance_nm)), key=lambda p: -p.area)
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
    return chart.derived(("goal_sampler", cfg), lambda: GoalSampler(chart, cfg))


def sample_goal(chart: Chart, pos_nm, rng: np.random.Generator, cfg: GoalConfig | None = None) -> tuple[float, float]:
    """A random goal in the set scope of a ship at ``pos_nm`` (§4.2): what the training environment draws when the OS
    reaches its goal. About a millisecond after the first call on a chart."""
    return goal_sampler(chart, cfg).sample(pos_nm, rng)
