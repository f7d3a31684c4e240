"""Radar lines (Eq. 15): n lines from each ship's centre, line i at relative bearing i · 360°/n clockwise from the bow.

Each line reads the distance (nm) to the nearest land or chart-edge segment, or to another ship of the same env, clipped
to the radar range. Ships appear to radar as discs of radius max(R, d · sin(h · Δ)), d the range to the ship, Δ the line
spacing (docs/model.md, "Radar lines"): the physical hull (R = L/2) up close, and far off a disc that subtends a
half-angle of h = 0.55 line spacings, so that at least one line crosses it at any range: a 7 m hull between lines 9.7°
apart would otherwise slip between them beyond 41 m. A line through that disc reads its near edge, at most sin(h · Δ) =
9 % short of the centre range. The default range, 5 nm, is the paper's figure for open-sea collision-risk detection
(§2.2) and covers every action area up to 40 kn of closing speed (r_a = 4.4 nm): every TS inside the action area is on
at least one line.

Hot loop: one compiled pass per step. Ships first, each tested only against the lines its disc spans; then each line
walks the chart's segment grid from the ship outward, jumping across empty blocks, and stops at the first hit, never
farther than a ship it already sees. Ended ships (``active`` False) are invisible and their lines read the full range.
The ray walk lives here rather than in ``geo.segment_index`` because numba's cache checks only the file of the function
it compiles: a kernel inlining code from another file would keep running a stale copy of it.
"""

from __future__ import annotations

from enum import IntEnum
from functools import lru_cache

import numba
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.geo.segment_index import SegmentGrid, chart_ids
from marine_marl.units import NM


class RadarHit(IntEnum):
    """What each line reads (``hit`` output)."""

    NONE = 0  # nothing within range: the line reads the range
    LAND = 1  # a coastline or chart-edge segment
    SHIP = 2  # another ship's disc


class RadarConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    n_lines: int = Field(37, ge=1, description="Number of radar lines, evenly spaced from the bow (Eq. 15).")
    range_nm: float = Field(5.0, gt=0.0, description="Radar range, nm: the longest a line reads.")
    ship_radius_nm: float = Field(
        3.5 / NM, ge=0.0, description="Radius of a ship's disc up close, nm: half the 7 m hull."
    )
    min_half_angle: float = Field(
        0.55,
        gt=0.5,
        description="Least half-angle a ship's disc subtends, in line spacings; above 0.5 a line always crosses it.",
    )

    def bearings(self) -> np.ndarray:
        """(n_lines,) relative bearings of the lines, rad clockwise from the bow."""
        return np.arange(self.n_lines) * (2.0 * np.pi / self.n_lines)


def cast_radar(
    grid: SegmentGrid,
    chart_id,
    pos: np.ndarray,
    heading: np.ndarray,
    active: np.ndarray,
    cfg: RadarConfig,
    out: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    parallel: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Radar lengths (B, N, n_lines) in nm, what each line hit (B, N, n_lines) int8 (``RadarHit``) and the ship it
    sees (B, N, n_lines) int32: that ship's index in its env where the line hit a ship, -1 elsewhere.

    ``pos`` (B, N, 2) nm, ``heading`` (B, N) compass rad, ``active`` (B, N) bool. ``chart_id`` (B,) int picks each
    env's chart in ``grid``; a scalar means every env uses that chart. ``out`` reuses preallocated arrays.
    ``parallel`` spreads the envs over numba's threads (worth it for large batches; results are identical).
    """
    B, N = pos.shape[:2]
    lengths, hit, ship = (
        out
        if out is not None
        else (
            np.empty((B, N, cfg.n_lines)),
            np.empty((B, N, cfg.n_lines), np.int8),
            np.empty((B, N, cfg.n_lines), np.int32),
        )
    )
    sin_rel, cos_rel, sin_min_half = line_constants(cfg.n_lines, cfg.min_half_angle)
    kernel = _radar_parallel if parallel else _radar_serial
    kernel(
        grid.kernel_args(),
        chart_ids(chart_id, B),
        np.ascontiguousarray(pos, dtype=np.float64),
        np.ascontiguousarray(heading, dtype=np.float64),
        np.ascontiguousarray(active, dtype=np.bool_),
        sin_rel,
        cos_rel,
        cfg.range_nm,
        cfg.ship_radius_nm,
        sin_min_half,
        lengths,
        hit,
        ship,
    )
    return lengths, hit, ship


@lru_cache(maxsize=8)
def line_constants(n_lines: int, min_half_angle: float) -> tuple[np.ndarray, np.ndarray, float]:
    """sin and cos of the line bearings, and sin of a ship's least half-angle: once per configuration, not per step."""
    b = RadarConfig(n_lines=n_lines, min_half_angle=min_half_angle).bearings()
    sin_rel, cos_rel = np.sin(b), np.cos(b)
    sin_rel.flags.writeable = cos_rel.flags.writeable = False
    return sin_rel, cos_rel, float(np.sin(min_half_angle * 2.0 * np.pi / n_lines))


# Jump across empty cells only when the jump spans more than this many: re-locating the ray in the grid after a jump
# costs about as much as two plain cell steps (measured: 3 is as fast as any in channels, 3-7x faster in open water).
_JUMP_MIN_CELLS = 3


@numba.njit(cache=True)
def _clip_slab(t_lo, t_hi, o, d, lo, hi):
    """Narrow [t_lo, t_hi] to where o + t d lies in [lo, hi] (empty: t_lo > t_hi)."""
    if d == 0.0:
        return (t_lo, t_hi) if lo <= o <= hi else (1.0, 0.0)
    ta, tb = (lo - o) / d, (hi - o) / d
    return max(t_lo, min(ta, tb)), min(t_hi, max(ta, tb))


@numba.njit(cache=True, error_model="numpy")
def cast_ray(grid, k, ox, oy, dx, dy, t_max):
    """Distance along the unit ray (ox, oy) + t (dx, dy) (nm) to the first segment of chart ``k`` of ``grid``
    (``SegmentGrid.kernel_args()``), or ``t_max`` if none is nearer."""
    origin, cell_nm = grid[0], grid[1]
    c = cell_nm[k]
    return walk_ray(grid, k, (ox - origin[k, 0]) / c, (oy - origin[k, 1]) / c, ox, oy, dx, dy, t_max)


@numba.njit(cache=True, inline="always", error_model="numpy")
def walk_ray(grid, k, gx, gy, ox, oy, dx, dy, t_max):
    """``cast_ray`` with the origin also given in cell units (gx, gy), so a caller casting many rays from one point
    converts it once.

    Walks the cells the ray crosses in order (Amanatides-Woo), jumping across guaranteed-empty blocks, and stops at
    the first cell whose exit lies beyond the best hit so far: a ray toward a near shore tests a few buckets, whatever
    the chart's size.
    """
    _, cell_nm, nx, ny, cell_base, cell_start, cell_segments, cell_clearance = grid
    c, nxk, nyk, base = cell_nm[k], nx[k], ny[k], cell_base[k]
    t, t_hi = 0.0, t_max  # t: where the ray enters the current cell, nm
    if not (0.0 <= gx < nxk and 0.0 <= gy < nyk):  # off the grid: it may still see the grid's segments
        t, t_hi = _clip_slab(0.0, t_max / c, gx, dx, 0.0, nxk)  # in cell units
        t, t_hi = _clip_slab(t, t_hi, gy, dy, 0.0, nyk)
        if t > t_hi:
            return t_max
        t, t_hi = t * c, t_hi * c
    step_x, step_y = (1 if dx > 0.0 else -1), (1 if dy > 0.0 else -1)
    per_x = c / abs(dx) if dx != 0.0 else np.inf  # ray length per cell crossed in x, nm
    per_y = c / abs(dy) if dy != 0.0 else np.inf
    best = t_max
    enter = True  # (re)locate the cell and its boundary crossings from the point at t
    ix = iy = 0
    next_x = next_y = 0.0
    while True:
        if enter:
            # at the ray's origin px, py = gx, gy exactly: two divisions spared on every ray
            px, py = (gx + t * dx / c, gy + t * dy / c) if t != 0.0 else (gx, gy)
            ix, iy = min(max(int(np.floor(px)), 0), nxk - 1), min(max(int(np.floor(py)), 0), nyk - 1)
            next_x = t + ((ix + 1 - px) if dx > 0.0 else (px - ix)) * per_x
            next_y = t + ((iy + 1 - py) if dy > 0.0 else (py - iy)) * per_y
            enter = False
        cell = base + iy * nxk + ix
        clear = cell_clearance[cell]
        if clear > _JUMP_MIN_CELLS:  # the cells within clear - 1 of this one are empty: jump across them
            t += (clear - 1) * c
            if t >= t_hi or t >= best:
                return best
            enter = True
            continue
        for m in range(cell_start[cell], cell_start[cell + 1]):
            ax, ay = cell_segments[m, 0], cell_segments[m, 1]
            ex, ey = cell_segments[m, 2] - ax, cell_segments[m, 3] - ay
            # o + t d = a + s e, solved by cross products. Branch-free: which side a segment falls is random, and a
            # mispredicted branch costs more than the test. Parallel (denom 0) gives inf or nan, which fail.
            denom = dx * ey - dy * ex
            wx, wy = ax - ox, ay - oy
            u = (wx * ey - wy * ex) / denom
            s = (wx * dy - wy * dx) / denom
            best = u if (u >= 0.0) & (u < best) & (s >= 0.0) & (s <= 1.0) else best
        t = min(next_x, next_y)
        if best <= t or t >= t_hi:
            return best
        if next_x < next_y:
            ix += step_x
            if ix < 0 or ix >= nxk:
                return best
            next_x += per_x
        else:
            iy += step_y
            if iy < 0 or iy >= nyk:
                return best
            next_y += per_y


@numba.njit(cache=True, error_model="numpy")
def _radar_serial(
    grid, chart_id, pos, heading, active, sin_rel, cos_rel, range_nm, ship_radius, sin_min_half, lengths, hit, ship
):
    for b in range(pos.shape[0]):
        radar_env(
            b,
            grid,
            chart_id[b],
            pos,
            heading,
            active,
            sin_rel,
            cos_rel,
            range_nm,
            ship_radius,
            sin_min_half,
            lengths,
            hit,
            ship,
        )


@numba.njit(cache=True, error_model="numpy", parallel=True)
def _radar_parallel(
    grid, chart_id, pos, heading, active, sin_rel, cos_rel, range_nm, ship_radius, sin_min_half, lengths, hit, ship
):
    for b in numba.prange(pos.shape[0]):
        radar_env(
            b,
            grid,
            chart_id[b],
            pos,
            heading,
            active,
            sin_rel,
            cos_rel,
            range_nm,
            ship_radius,
            sin_min_half,
            lengths,
            hit,
            ship,
        )


@numba.njit(cache=True, error_model="numpy", inline="always")
def radar_env(
    b, grid, k, pos, heading, active, sin_rel, cos_rel, range_nm, ship_radius, sin_min_half, lengths, hit, ship
):
    """Every line of every ship of env ``b``, on chart ``k``. Inlined where it is called: a compiled pass that calls
    it must use error_model="numpy" too, for the segment test's divisions by zero."""
    origin, cell_nm = grid[0], grid[1]
    N, n = pos.shape[1], sin_rel.shape[0]
    spacing = 2.0 * np.pi / n
    for i in range(N):
        for m in range(n):
            lengths[b, i, m] = range_nm
            hit[b, i, m] = RadarHit.NONE
            ship[b, i, m] = -1
        if not active[b, i]:
            continue
        ox, oy, psi = pos[b, i, 0], pos[b, i, 1], heading[b, i]
        # Other ships: only the lines whose bearings the disc spans.
        for j in range(N):
            if j == i or not active[b, j]:
                continue
            rx, ry = pos[b, j, 0] - ox, pos[b, j, 1] - oy
            d = np.sqrt(rx * rx + ry * ry)
            radius = max(ship_radius, d * sin_min_half)
            if d - radius >= range_nm:
                continue
            if d <= radius:  # overlapping hulls: every line is blocked at the centre
                for m in range(n):
                    lengths[b, i, m] = 0.0
                    hit[b, i, m] = RadarHit.SHIP
                    ship[b, i, m] = j
                continue
            beta = (np.arctan2(rx, ry) - psi) % (2.0 * np.pi)
            half = np.arcsin(radius / d)
            for q in range(int(np.ceil((beta - half) / spacing)), int(np.floor((beta + half) / spacing)) + 1):
                phi = q * spacing - beta
                across = d * np.sin(phi)
                t = d * np.cos(phi) - np.sqrt(max(radius * radius - across * across, 0.0))
                m = q % n
                if t < lengths[b, i, m]:
                    lengths[b, i, m] = t
                    hit[b, i, m] = RadarHit.SHIP
                    ship[b, i, m] = j
        # Land and chart edge, each line no farther than the ship it already sees.
        sp, cp = np.sin(psi), np.cos(psi)
        gx, gy = (ox - origin[k, 0]) / cell_nm[k], (oy - origin[k, 1]) / cell_nm[k]
        for m in range(n):
            dx = sp * cos_rel[m] + cp * sin_rel[m]  # sin(psi + bearing): east
            dy = cp * cos_rel[m] - sp * sin_rel[m]  # cos(psi + bearing): north
            t = walk_ray(grid, k, gx, gy, ox, oy, dx, dy, lengths[b, i, m])
            if t < lengths[b, i, m]:
                lengths[b, i, m] = t
                hit[b, i, m] = RadarHit.LAND
                ship[b, i, m] = -1
