"""A uniform grid of segment buckets, so a ray or a distance query tests only the segments near it.

Built once per chart (shapely and numpy at load time), read by compiled kernels every step. The layout is CSR: the
segments crossing cell ``c`` of chart ``k`` are rows ``cell_start[cell_base[k] + c]`` to
``cell_start[cell_base[k] + c + 1]`` of ``cell_segments`` (their coordinates, copied in bucket order so a kernel reads
one cell's segments from contiguous memory) and of ``cell_items`` (their row in ``segments``). Cells are numbered
row-major, ``c = iy * nx + ix``. Several charts can live in one grid (``SegmentGrid.concat``): each environment of a
batch then names its chart by index, which is how training mixes many generated waters in one batch.

Each cell also stores its clearance: the chessboard distance, in cells, to the nearest cell holding a segment. A ray in
open water (``sensing.radar.cast_ray``) jumps across the empty block that clearance guarantees instead of stepping cell
by cell, so small cells (few segments per bucket) cost little where there is nothing to hit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True, eq=False)
class SegmentGrid:
    """Segment buckets of one or more charts; every per-chart array has one entry per chart (length ``n_charts``)."""

    origin: np.ndarray  # (C, 2) float64: lower-left corner of each chart's grid, nm
    cell_nm: np.ndarray  # (C,) float64: cell side, nm
    nx: np.ndarray  # (C,) int64: cells along x (east)
    ny: np.ndarray  # (C,) int64: cells along y (north)
    cell_base: np.ndarray  # (C,) int64: index of each chart's first cell in cell_start
    cell_start: np.ndarray  # (n_cells + 1,) int64: CSR row pointers over all charts' cells
    cell_items: np.ndarray  # (K,) int64: row in ``segments`` of each bucket entry
    cell_segments: np.ndarray  # (K, 4) float64: that segment's [x0, y0, x1, y1], nm
    cell_clearance: np.ndarray  # (n_cells,) int32: chessboard distance to the nearest non-empty cell, cells
    segments: np.ndarray  # (S, 4) float64: every chart's segments, chart after chart

    @property
    def n_charts(self) -> int:
        return len(self.cell_nm)

    @classmethod
    def build(cls, segments: np.ndarray, cell_nm: float, pad_frac: float = 1e-9) -> SegmentGrid:
        """Bucket the (S, 4) segments [x0, y0, x1, y1] (nm) of one chart into square cells of side ``cell_nm``.

        A segment goes into every cell whose box it touches, the box grown by ``pad_frac`` of a cell so that a hit on a
        cell's edge, computed in floating point, is still found from either side.
        """
        seg = np.ascontiguousarray(segments, dtype=np.float64).reshape(-1, 4)
        if not cell_nm > 0.0:
            raise ValueError(f"cell_nm must be positive, got {cell_nm}")
        pad = pad_frac * cell_nm
        if len(seg) == 0:
            lo, nx, ny = np.zeros(2), 1, 1
        else:
            xy = seg.reshape(-1, 2)
            lo = xy.min(axis=0) - pad
            span = xy.max(axis=0) + pad - lo
            nx, ny = (max(1, int(np.ceil(s / cell_nm))) for s in span)

        # Candidate cells: the bounding box of each segment, grown by more than the pad; keep those whose padded box
        # the segment really touches.
        ix0, iy0, ix1, iy1 = (
            np.clip(np.floor((seg[:, k] - lo[k % 2] + 2 * sgn * pad) / cell_nm).astype(np.int64), 0, n - 1)
            for k, sgn, n in ((0, -1, nx), (1, -1, ny), (2, 1, nx), (3, 1, ny))
        )
        x_lo, x_hi = np.minimum(ix0, ix1), np.maximum(ix0, ix1)
        y_lo, y_hi = np.minimum(iy0, iy1), np.maximum(iy0, iy1)
        w, h = x_hi - x_lo + 1, y_hi - y_lo + 1
        owner = np.repeat(np.arange(len(seg)), w * h)
        local = np.arange(len(owner)) - np.repeat(np.cumsum(w * h) - w * h, w * h)
        cx = x_lo[owner] + local % w[owner]
        cy = y_lo[owner] + local // w[owner]
        box_lo = lo + np.stack([cx, cy], axis=1) * cell_nm - pad
        keep = _segment_touches_box(seg[owner], box_lo, box_lo + cell_nm + 2.0 * pad)
        owner, cell = owner[keep], (cy * nx + cx)[keep]

        order = np.argsort(cell, kind="stable")  # stable: bucket contents in segment order, deterministic
        items = owner[order]
        counts = np.bincount(cell, minlength=nx * ny)
        cell_start = np.zeros(nx * ny + 1, dtype=np.int64)
        np.cumsum(counts, out=cell_start[1:])
        return cls(
            origin=lo.reshape(1, 2),
            cell_nm=np.array([float(cell_nm)]),
            nx=np.array([nx], dtype=np.int64),
            ny=np.array([ny], dtype=np.int64),
            cell_base=np.zeros(1, dtype=np.int64),
            cell_start=cell_start,
            cell_items=items.astype(np.int64),
            cell_segments=np.ascontiguousarray(seg[items]),
            cell_clearance=_chessboard_clearance(counts.reshape(ny, nx) > 0).ravel(),
            segments=seg,
        )

    @classmethod
    def of_charts(cls, charts: Sequence, cell_nm: float) -> tuple[SegmentGrid, np.ndarray, list]:
        """One grid of the distinct charts (by identity) among ``charts``, one per environment: the grid, each
        environment's chart id in it, and the distinct charts in chart-id order."""
        distinct, chart_id = [], np.zeros(len(charts), np.int64)
        for b, chart in enumerate(charts):
            if all(c is not chart for c in distinct):
                distinct.append(chart)
            chart_id[b] = next(k for k, c in enumerate(distinct) if c is chart)
        return cls.concat([c.segment_grid(cell_nm) for c in distinct]), chart_id, distinct

    @classmethod
    def concat(cls, grids: list[SegmentGrid]) -> SegmentGrid:
        """One grid holding every chart of ``grids``, in order: chart ids 0..n-1 follow the list (and nest)."""
        cell_base, cell_start, items, seg_offset, cell_offset, item_offset = [], [np.zeros(1, np.int64)], [], 0, 0, 0
        for g in grids:
            cell_base.append(g.cell_base + cell_offset)
            cell_start.append(g.cell_start[1:] + item_offset)
            items.append(g.cell_items + seg_offset)
            cell_offset += len(g.cell_start) - 1
            item_offset += len(g.cell_items)
            seg_offset += len(g.segments)
        return cls(
            origin=np.concatenate([g.origin for g in grids]),
            cell_nm=np.concatenate([g.cell_nm for g in grids]),
            nx=np.concatenate([g.nx for g in grids]),
            ny=np.concatenate([g.ny for g in grids]),
            cell_base=np.concatenate(cell_base),
            cell_start=np.concatenate(cell_start),
            cell_items=np.concatenate(items),
            segments=np.concatenate([g.segments for g in grids]),
            cell_segments=np.concatenate([g.cell_segments for g in grids]),
            cell_clearance=np.concatenate([g.cell_clearance for g in grids]),
        )

    def kernel_args(self) -> tuple:
        """The grid's arrays as one tuple, the form compiled kernels take it in."""
        return (
            self.origin,
            self.cell_nm,
            self.nx,
            self.ny,
            self.cell_base,
            self.cell_start,
            self.cell_segments,
            self.cell_clearance,
        )

    def farthest_in_sight(
        self,
        chart_id,
        pos: np.ndarray,
        route: np.ndarray,
        route_idx: np.ndarray,
        route_len: np.ndarray,
        active: np.ndarray,
        clearance_nm: float,
    ) -> np.ndarray:
        """(B, N) int: for each active ship, the farthest of its route points from ``route_idx`` on that is in sight:
        the straight track to it keeps more than ``clearance_nm`` from land (``track_is_clear``). ``route_idx`` itself
        where none beyond it is. ``route`` (B, N, K, 2) nm with ``route_len`` (B, N) points each."""
        B = pos.shape[0]
        out = np.array(route_idx, dtype=np.int64)
        _sight_kernel(
            self.kernel_args(),
            chart_ids(chart_id, B),
            np.ascontiguousarray(pos, dtype=np.float64),
            np.ascontiguousarray(route, dtype=np.float64),
            np.ascontiguousarray(route_len, dtype=np.int64),
            np.ascontiguousarray(active, dtype=np.bool_),
            float(clearance_nm),
            out,
        )
        return out

    def in_sight(
        self, chart_id, pos: np.ndarray, point: np.ndarray, active: np.ndarray, clearance_nm: float
    ) -> np.ndarray:
        """(B, N) bool: the straight track from each active ship to its ``point`` (B, N, 2) keeps more than
        ``clearance_nm`` from land: ``farthest_in_sight`` over a route of that one point."""
        B, N = pos.shape[:2]
        return (
            self.farthest_in_sight(
                chart_id,
                pos,
                point[:, :, None, :],
                np.full((B, N), -1),
                np.ones((B, N), np.int64),
                active,
                clearance_nm,
            )
            == 0
        )

    def nearest_distance(
        self, chart_id: np.ndarray, pos: np.ndarray, active: np.ndarray, max_nm: float, out: np.ndarray | None = None
    ) -> np.ndarray:
        """Distance (nm) from each ship at ``pos`` (B, N, 2) to its env's nearest segment, capped at ``max_nm``.

        ``chart_id`` (B,) picks each env's chart. Inactive ships get ``max_nm``. With ``max_nm`` = d_collision this is
        the land part of Eq. 18's obstacle distance, exact (radar lines only sample it).
        """
        B, N = pos.shape[:2]
        out = np.empty((B, N)) if out is None else out
        _nearest_kernel(
            self.kernel_args(),
            np.ascontiguousarray(chart_id, dtype=np.int64),
            np.ascontiguousarray(pos, dtype=np.float64),
            np.ascontiguousarray(active, dtype=np.bool_),
            float(max_nm),
            out,
        )
        return out


def chart_ids(chart_id, n_envs: int) -> np.ndarray:
    """(B,) int64 for a kernel: each env's chart in the grid; a scalar names one chart for every env."""
    ids = np.asarray(chart_id, dtype=np.int64)
    return (
        ids
        if ids.shape == (n_envs,) and ids.flags.c_contiguous
        else np.ascontiguousarray(np.broadcast_to(ids, (n_envs,)))
    )


def _segment_touches_box(seg: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Vectorised Liang-Barsky: does each segment [x0, y0, x1, y1] meet the closed box [lo, hi]?"""
    a, d = seg[:, :2], seg[:, 2:] - seg[:, :2]
    u0, u1 = np.zeros(len(seg)), np.ones(len(seg))
    ok = np.ones(len(seg), dtype=bool)
    for p, q in ((-d, a - lo), (d, hi - a)):
        for k in range(2):
            pk, qk = p[:, k], q[:, k]
            ok &= ~((pk == 0.0) & (qk < 0.0))
            with np.errstate(divide="ignore", invalid="ignore"):
                r = qk / pk
            u0 = np.where(pk < 0.0, np.maximum(u0, r), u0)
            u1 = np.where(pk > 0.0, np.minimum(u1, r), u1)
    return ok & (u0 <= u1)


@numba.njit(cache=True)
def _chessboard_clearance(occupied):
    """(ny, nx) int32 chessboard distance of each cell to the nearest occupied one (0 there), by the exact two-pass
    chamfer; cells beyond the grid count as empty, and a grid with nothing in it gets ny + nx everywhere."""
    ny, nx = occupied.shape
    far = ny + nx
    d = np.where(occupied, 0, far).astype(np.int32)
    for iy in range(ny):
        for ix in range(nx):
            for jy, jx in ((iy - 1, ix - 1), (iy - 1, ix), (iy - 1, ix + 1), (iy, ix - 1)):
                if 0 <= jy and 0 <= jx < nx:
                    d[iy, ix] = min(d[iy, ix], d[jy, jx] + 1)
    for iy in range(ny - 1, -1, -1):
        for ix in range(nx - 1, -1, -1):
            for jy, jx in ((iy + 1, ix + 1), (iy + 1, ix), (iy + 1, ix - 1), (iy, ix + 1)):
                if jy < ny and 0 <= jx < nx:
                    d[iy, ix] = min(d[iy, ix], d[jy, jx] + 1)
    return d


@numba.njit(cache=True, inline="always")
def _point_segment_distance(px, py, ax, ay, ex, ey):
    """Distance from (px, py) to the segment from (ax, ay) along (ex, ey)."""
    ee = ex * ex + ey * ey
    s = ((px - ax) * ex + (py - ay) * ey) / ee if ee > 0.0 else 0.0
    s = min(max(s, 0.0), 1.0)
    qx, qy = ax + s * ex - px, ay + s * ey - py
    return np.sqrt(qx * qx + qy * qy)


@numba.njit(cache=True)
def _nearest_kernel(grid, chart_id, pos, active, max_nm, out):
    for b in range(pos.shape[0]):
        nearest_env(b, grid, chart_id, pos, active, max_nm, out)


@numba.njit(cache=True)
def nearest_env(b, grid, chart_id, pos, active, max_nm, out):
    """``nearest_distance`` for environment ``b``'s ships, into ``out[b]`` (a compiled pass calls it per env)."""
    origin, cell_nm, nx, ny, cell_base, cell_start, cell_segments, _ = grid
    k = chart_id[b]
    x0, y0, c, nxk, nyk, base = origin[k, 0], origin[k, 1], cell_nm[k], nx[k], ny[k], cell_base[k]
    for i in range(pos.shape[1]):
        best = max_nm
        if active[b, i]:
            px, py = pos[b, i, 0], pos[b, i, 1]
            ix0 = max(int(np.floor((px - max_nm - x0) / c)), 0)
            ix1 = min(int(np.floor((px + max_nm - x0) / c)), nxk - 1)
            iy0 = max(int(np.floor((py - max_nm - y0) / c)), 0)
            iy1 = min(int(np.floor((py + max_nm - y0) / c)), nyk - 1)
            for iy in range(iy0, iy1 + 1):
                for ix in range(ix0, ix1 + 1):
                    cell = base + iy * nxk + ix
                    for m in range(cell_start[cell], cell_start[cell + 1]):
                        ax, ay = cell_segments[m, 0], cell_segments[m, 1]
                        best = min(
                            best,
                            _point_segment_distance(px, py, ax, ay, cell_segments[m, 2] - ax, cell_segments[m, 3] - ay),
                        )
        out[b, i] = best


@numba.njit(cache=True)
def track_is_clear(grid, k, ax, ay, bx, by, clearance):
    """Does the straight track from (ax, ay) to (bx, by) keep more than ``clearance`` (nm) from every segment of chart
    ``k``? Exact: each segment near the track is measured, segment to segment (``grid`` as ``kernel_args``)."""
    origin, cell_nm, nx, ny, cell_base, cell_start, cell_segments, _ = grid
    x0, y0, c, nxk, nyk, base = origin[k, 0], origin[k, 1], cell_nm[k], nx[k], ny[k], cell_base[k]
    ex, ey = bx - ax, by - ay
    reach = clearance + 0.7072 * c  # a cell whose centre is farther from the track holds nothing within clearance
    ix0 = max(int(np.floor((min(ax, bx) - clearance - x0) / c)), 0)
    ix1 = min(int(np.floor((max(ax, bx) + clearance - x0) / c)), nxk - 1)
    iy0 = max(int(np.floor((min(ay, by) - clearance - y0) / c)), 0)
    iy1 = min(int(np.floor((max(ay, by) + clearance - y0) / c)), nyk - 1)
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            if _point_segment_distance(x0 + (ix + 0.5) * c, y0 + (iy + 0.5) * c, ax, ay, ex, ey) > reach:
                continue
            cell = base + iy * nxk + ix
            for m in range(cell_start[cell], cell_start[cell + 1]):
                px, py, qx, qy = cell_segments[m, 0], cell_segments[m, 1], cell_segments[m, 2], cell_segments[m, 3]
                fx, fy = qx - px, qy - py
                # crossing: each segment's ends on opposite sides of the other's line
                if (ex * (py - ay) - ey * (px - ax)) * (ex * (qy - ay) - ey * (qx - ax)) < 0.0 and (
                    fx * (ay - py) - fy * (ax - px)
                ) * (fx * (by - py) - fy * (bx - px)) < 0.0:
                    return False
                d = min(
                    _point_segment_distance(px, py, ax, ay, ex, ey),
                    _point_segment_distance(qx, qy, ax, ay, ex, ey),
                    _point_segment_distance(ax, ay, px, py, fx, fy),
                    _point_segment_distance(bx, by, px, py, fx, fy),
                )
                if d <= clearance:
                    return False
    return True


@numba.njit(cache=True)
def _sight_kernel(grid, chart_id, pos, route, route_len, active, clearance, out):
    for b in range(pos.shape[0]):
        k = chart_id[b]
        for i in range(pos.shape[1]):
            if not active[b, i]:
                continue
            for j in range(route_len[b, i] - 1, out[b, i], -1):  # farthest first: the first in sight wins
                if track_is_clear(grid, k, pos[b, i, 0], pos[b, i, 1], route[b, i, j, 0], route[b, i, j, 1], clearance):
                    out[b, i] = j
                    break
