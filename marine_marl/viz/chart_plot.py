"""Drawing a chart and ships on matplotlib axes; shared by the scenario plot and the episode figures."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import shapely

LAND = "#d9c9a3"
WATER = "#dcecf5"
SHORE = "#8a7a55"
# Text as given: a scenario's name or a path may hold $ or \, which mathtext (or TeX, if a matplotlibrc asks for it)
# would read as markup and fail on when the figure is saved.
PLAIN_TEXT = {"parse_math": False, "usetex": False}


def draw_chart(ax, chart, extent=None):
    """Water as the background, land polygons filled; ``extent`` = (x0, y0, x1, y1) nm to show."""
    ax.set_facecolor(WATER)
    for poly in chart.land_polygons:
        xy = shapely.get_coordinates(poly.exterior)
        ax.fill(xy[:, 0], xy[:, 1], color=LAND, ec=SHORE, lw=0.6, zorder=1)
        for hole in poly.interiors:  # water inside land (a lake) drawn back over it
            hxy = np.asarray(hole.coords)
            ax.fill(hxy[:, 0], hxy[:, 1], color=WATER, ec=SHORE, lw=0.6, zorder=1)
    x0, y0, x1, y1 = extent or chart.bounds
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x east (nm)")
    ax.set_ylabel("y north (nm)")


def draw_ship(ax, x, y, heading_deg, label, color, size_nm):
    """A ship as an arrow-shaped marker pointing along its compass heading, with its id; returns the artists."""
    h = math.radians(heading_deg)
    fwd = np.array([math.sin(h), math.cos(h)])
    stb = np.array([math.cos(h), -math.sin(h)])
    p = np.array([x, y])
    hull = np.array(
        [
            p + fwd * size_nm,
            p - fwd * size_nm * 0.6 + stb * size_nm * 0.45,
            p - fwd * size_nm * 0.6 - stb * size_nm * 0.45,
        ]
    )
    poly = ax.fill(hull[:, 0], hull[:, 1], color=color, zorder=5)
    text = ax.annotate(
        label,
        (x, y),
        xytext=(6, 6),
        textcoords="offset points",
        fontsize=9,
        color=color,
        zorder=6,
        weight="bold",
        **PLAIN_TEXT,
    )
    return [*poly, text]


def ship_colors(n):
    others = [plt.get_cmap("tab10")(i) for i in (0, 1, 2, 4, 5, 6, 8, 9)]  # tab10 without its red, kept for the OS
    return ["#c0392b"] + [others[i % len(others)] for i in range(n - 1)]


def extent_around(points, margin_nm, bounds, min_aspect: float = 0.6):
    """A view around points (N, 2) with a margin, its short side at least ``min_aspect`` of its long one, clipped to
    the chart bounds."""
    pts = np.asarray(points, float)
    lo, hi = pts.min(axis=0) - margin_nm, pts.max(axis=0) + margin_nm
    size = hi - lo
    grow = np.maximum(min_aspect * size.max() - size, 0.0) / 2.0
    lo, hi = lo - grow, hi + grow
    bx0, by0, bx1, by1 = bounds
    return max(lo[0], bx0), max(lo[1], by0), min(hi[0], bx1), min(hi[1], by1)


def draw_domain(ax, x, y, heading, radii_nm, bearings, color, **kw):
    """The ship domain polygon (Eq. 1): radius radii_nm[i] along relative bearing bearings[i] (rad from the bow)."""
    a = heading + np.r_[bearings, bearings[:1]]
    r = np.r_[radii_nm, radii_nm[:1]]
    return ax.plot(x + r * np.sin(a), y + r * np.cos(a), color=color, lw=0.8, **kw)[0]


def draw_circle(ax, x, y, radius_nm, color, **kw):
    """A circle, e.g. the action area (Eq. 2)."""
    t = np.linspace(0.0, 2.0 * np.pi, 73)
    return ax.plot(x + radius_nm * np.sin(t), y + radius_nm * np.cos(t), color=color, lw=0.8, ls=":", **kw)[0]
