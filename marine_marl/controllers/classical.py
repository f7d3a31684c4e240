"""What the classical baselines (DWA, APF, VO: ``dwa.py``, ``apf.py``, ``vo.py``) share: land from the radar lines,
the free run along a candidate heading, and the straight-line motion of the other ships.

The radar lines see land and ships alike. The baselines treat ships through their reported motion (the encounter
report's geometry and each ship's heading and speed), so a line whose reading is explained by a ship is taken out of
the land picture first; otherwise a TS would count twice, once as moving and once as a rock.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.controllers.base import ShipView
from marine_marl.units import wrap_pi

S_PER_H = 3600.0  # knots are nm per hour


class LandConfig(BaseModel):
    """How the baselines read land from the radar lines."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    echo_bearing_lines: float = Field(
        1.0, gt=0.0, description="A line within this many line spacings of a ship's bearing may show that ship."
    )
    echo_range_frac: float = Field(
        0.15,
        ge=0.0,
        description="... if it reads within this fraction of the ship's range (a ship's disc reads up to 9 % short).",
    )
    echo_range_min_nm: float = Field(0.02, ge=0.0, description="... or within this distance of it, nm.")
    half_width_nm: float = Field(
        0.2,
        gt=0.0,
        description="Half-width of the corridor a heading must keep clear "
        "of land, nm: d_collision 0.136 nm plus a margin.",
    )


def line_bearings(view: ShipView) -> np.ndarray:
    """(n_lines,) relative bearings of the radar lines, rad clockwise from the bow."""
    n = view.radar_nm.shape[-1]
    return np.arange(n) * (2.0 * np.pi / n)


def others(view: ShipView) -> np.ndarray:
    """(B, N, N) bool: pair [b, i, j] is another ship that is still sailing."""
    n = view.active.shape[1]
    return view.active[:, None, :] & ~np.eye(n, dtype=bool)


def land_lines(view: ShipView, cfg: LandConfig) -> np.ndarray:
    """(B, N, n_lines) radar readings of land, nm; lines that show another ship read infinity (free)."""
    rep, bearings = view.encounters, line_bearings(view)
    spacing = bearings[1] if len(bearings) > 1 else 2.0 * np.pi
    # (B, N, N, L): does line l of ship i fall on ship j, at ship j's range?
    off = np.abs(wrap_pi(bearings[None, None, None, :] - rep.rel_bearing[..., None]))
    reading = view.radar_nm[:, :, None, :]
    tol = np.maximum(cfg.echo_range_frac * rep.range_nm, cfg.echo_range_min_nm)[..., None]
    echo = (
        (off <= cfg.echo_bearing_lines * spacing)
        & (np.abs(reading - rep.range_nm[..., None]) <= tol)
        & others(view)[..., None]
    )
    return np.where(echo.any(axis=2), np.inf, view.radar_nm)


def free_run(land: np.ndarray, bearings: np.ndarray, rel_heading: np.ndarray, half_width_nm: float) -> np.ndarray:
    """(B, N, C) nm: how far each ship can sail along each candidate heading (relative to its bow, (B, N, C) rad)
    before a land reading comes within ``half_width_nm`` of its track; infinite when none does.

    The radar readings are land points around the ship; a point ahead of the track and closer to it than the
    half-width blocks it at its distance along the track.
    """
    alpha = bearings[None, None, None, :] - rel_heading[..., None]  # (B, N, C, L)
    d = land[:, :, None, :]
    finite = np.isfinite(d)
    d = np.where(finite, d, 0.0)
    along, across = d * np.cos(alpha), d * np.sin(alpha)
    blocks = finite & (along > 0.0) & (np.abs(across) < half_width_nm)
    return np.where(blocks, along, np.inf).min(axis=-1)


def heading_room(
    view: ShipView, cfg: LandConfig, rel_heading: np.ndarray, land_run_nm: float
) -> tuple[np.ndarray, np.ndarray]:
    """The free run along each candidate heading (``free_run`` on the land lines), and the run a heading needs:
    ``land_run_nm``, never more than to the goal plus the corridor's half-width. Both (B, N, C) nm."""
    run = free_run(land_lines(view, cfg), line_bearings(view), rel_heading, cfg.half_width_nm)
    d_goal = np.linalg.norm(view.target - view.pos, axis=-1)[..., None]
    return run, np.minimum(land_run_nm, d_goal + cfg.half_width_nm)


def velocity(heading: np.ndarray, speed_kn: np.ndarray) -> np.ndarray:
    """(..., 2) nm/s, x east, y north, of ships sailing ``heading`` (compass rad) at ``speed_kn``."""
    return np.stack([np.sin(heading), np.cos(heading)], axis=-1) * (speed_kn / S_PER_H)[..., None]


def min_distance(rel_pos: np.ndarray, rel_vel: np.ndarray, horizon_s: float) -> np.ndarray:
    """Least distance over [0, horizon_s] of a pair whose relative position (..., 2) nm changes at ``rel_vel``
    (..., 2) nm/s: the closest point of approach, clipped to the horizon."""
    vv = np.sum(rel_vel * rel_vel, axis=-1)
    t = np.clip(-np.sum(rel_pos * rel_vel, axis=-1) / np.where(vv > 0.0, vv, 1.0), 0.0, horizon_s)
    return np.linalg.norm(rel_pos + rel_vel * t[..., None], axis=-1)


def commands(rudder_deg: np.ndarray, speed_kn: np.ndarray) -> np.ndarray:
    """(B, N, 2) [rudder deg, speed kn], the controllers' output."""
    return np.stack([rudder_deg, speed_kn], axis=-1)
