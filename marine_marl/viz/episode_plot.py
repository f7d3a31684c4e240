"""The episode figure, laid out as the paper's Fig. 9: tracks on the chart with time marks, and the own ship's rudder
angle and speed over time."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from marine_marl.viz.chart_plot import PLAIN_TEXT, draw_chart, draw_ship, extent_around, ship_colors


def plot_episode(ep, out_path, mark_every_s: float = 100.0, margin_nm: float = 1.0):
    chart = ep.scenario.chart()
    alive = [np.flatnonzero(np.r_[True, ep.active[:-1, i]]) for i in range(len(ep.ids))]
    pts = np.vstack([ep.pos[k, i] for i, k in enumerate(alive)] + [np.array([s.goal for s in ep.scenario.ships])])
    extent = extent_around(pts, margin_nm, chart.bounds)
    size = max(extent[2] - extent[0], extent[3] - extent[1]) / 70.0

    fig = plt.figure(figsize=(13, 7))
    grid = fig.add_gridspec(2, 2, width_ratios=[1.35, 1.0])
    ax = fig.add_subplot(grid[:, 0])
    draw_chart(ax, chart, extent)
    every = max(1, int(round(mark_every_s / ep.scenario.dt_s)))
    for i, (sid, color) in enumerate(zip(ep.ids, ship_colors(len(ep.ids)))):
        k = alive[i]
        xy = ep.pos[k, i]
        ax.plot(xy[:, 0], xy[:, 1], color=color, lw=1.4, zorder=3)
        marks = k[::every]
        ax.plot(ep.pos[marks, i, 0], ep.pos[marks, i, 1], "o", ms=3, color=color, zorder=4)
        for m in marks[::2][1:]:
            ax.annotate(
                f"{ep.t[m]:.0f}", ep.pos[m, i], fontsize=6, color=color, xytext=(3, -8), textcoords="offset points"
            )
        ax.plot(*ep.scenario.ships[i].goal, marker="*", ms=11, color=color, zorder=4)
        draw_ship(ax, *ep.pos[k[-1], i], ep.heading_deg[k[-1], i], f"{sid} ({ep.outcome[i]})", color, size)
    ax.set_title(f"{ep.scenario.name}: tracks, marks every {mark_every_s:g} s", **PLAIN_TEXT)
    ax.grid(True, lw=0.3, alpha=0.5)

    own = next(i for i, s in enumerate(ep.scenario.ships) if s.role == "own")
    k = alive[own]
    ax_r = fig.add_subplot(grid[0, 1])
    ax_r.plot(ep.t[k], ep.rudder_deg[k, own], color="#c0392b", label="rudder angle")
    ax_r.plot(ep.t[k], ep.command[k, own, 0], color="#c0392b", lw=0.8, ls="--", alpha=0.7, label="commanded")
    if ep.on_autopilot[k, own].any():  # the command in force over (t - dt, t] was set at t - dt
        ax_r.fill_between(
            ep.t[k] - ep.scenario.dt_s,
            -27,
            27,
            where=ep.on_autopilot[k, own],
            step="post",
            color="#95a5a6",
            alpha=0.2,
            lw=0,
            label="transit autopilot",
        )
    ax_r.set_ylabel("rudder (deg, + starboard)")
    ax_r.set_ylim(-27, 27)
    ax_r.legend(fontsize=8, loc="upper right")
    ax_r.grid(True, lw=0.3)
    ax_v = fig.add_subplot(grid[1, 1], sharex=ax_r)
    ax_v.plot(ep.t[k], ep.speed_kn[k, own], color="#2c3e50", label="speed over ground")
    ax_v.plot(ep.t[k], ep.command[k, own, 1], color="#2c3e50", lw=0.8, ls="--", alpha=0.7, label="commanded")
    ax_v.set_ylabel("speed (kn)")
    ax_v.set_xlabel("time (s)")
    ax_v.set_ylim(0, 21)
    ax_v.legend(fontsize=8, loc="lower right")
    ax_v.grid(True, lw=0.3)
    ax_r.set_title(f"own ship {ep.ids[own]}", **PLAIN_TEXT)
    fig.tight_layout()
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_path, dpi=110)
    plt.close(fig)
