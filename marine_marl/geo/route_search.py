"""Routes through a chart's water: a breadth-first search over a grid of the water kept clear of land, shortened by
string pulling. The generator routes the OS's start to its goal with it (docs/model.md, "Waypoints and
the voyage plan")."""

from __future__ import annotations

import numpy as np
import shapely

from marine_marl.geo.chart import Chart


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
    relaxed = chart.eroded(clearance_nm - cell_nm)
    x0, y0, x1, y1 = chart.bounds

    def make_grid():
        xs, ys = np.arange(x0 + cell_nm / 2, x1, cell_nm), np.arange(y0 + cell_nm / 2, y1, cell_nm)
        gx, gy = np.meshgrid(xs, ys)
        return xs, ys, shapely.contains_xy(relaxed, gx, gy)

    xs, ys, free = chart.derived(("route_grid", round(clearance_nm, 9), cell_nm), make_grid)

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
