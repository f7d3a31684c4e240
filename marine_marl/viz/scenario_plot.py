"""The scenario plot: chart, ships at their starts with headings, routes to their goals, ids, and the own ship's
action area (Eq. 2, against a stationary target, default D_f) at the start."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from marine_marl.sensing.action_area import ActionAreaConfig, action_area_radius
from marine_marl.viz.chart_plot import PLAIN_TEXT, draw_chart, draw_circle, draw_ship, extent_around, ship_colors


def plot_scenario(scenario, out_path, margin_nm: float = 1.5):
    chart = scenario.chart()
    pts = [p for s in scenario.ships for p in (s.start, *s.route)]
    extent = extent_around(pts, margin_nm, chart.bounds)
    size = max(extent[2] - extent[0], extent[3] - extent[1]) / 60.0
    fig, ax = plt.subplots(figsize=(8, 8))
    draw_chart(ax, chart, extent)
    for ship, color in zip(scenario.ships, ship_colors(len(scenario.ships))):
        xs, ys = zip(ship.start, *ship.route)
        ax.plot(xs, ys, "--", color=color, lw=1.2, zorder=3)
        ax.plot(*ship.goal, marker="*", ms=12, color=color, zorder=4)
        draw_ship(ax, *ship.start, ship.heading_deg, f"{ship.id} {ship.speed_kn:g} kn", color, size)
        if ship.role == "own":
            draw_circle(ax, *ship.start, float(action_area_radius(ship.speed_kn, ActionAreaConfig())), color)
    ax.set_title(f"{scenario.name}" + (f" — {scenario.map}" if scenario.map else " — open water"), **PLAIN_TEXT)
    ax.grid(True, lw=0.3, alpha=0.5)
    fig.tight_layout()
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
