"""Synthetic charts for the sensing tests."""

from __future__ import annotations

import numpy as np


def synthetic_channel(n_segments: int, length_nm: float = 40.0, width_nm: float = 1.0, seed: int = 0):
    """A meandering channel of about ``n_segments`` segments (two wiggly banks and the chart's box), and a function
    ``centre(x) -> (y, half_width)`` of its water. Returns (segments (S, 4) nm, centre)."""
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0.0, 2.0 * np.pi, 3)

    def centre(x):
        y = 1.2 * np.sin(2.0 * np.pi * x / 7.0 + phase[0]) + 0.4 * np.sin(2.0 * np.pi * x / 2.3 + phase[1])
        return y, 0.5 * width_nm * (1.0 + 0.3 * np.sin(2.0 * np.pi * x / 3.1 + phase[2]))

    n_bank = max(2, (n_segments - 4) // 2 + 1)
    x = np.linspace(0.0, length_nm, n_bank)
    y, half = centre(x)
    jitter = 0.02 * width_nm * rng.standard_normal((2, n_bank))  # small-scale coastline roughness
    banks = [np.column_stack([x, y + s * half + jitter[k]]) for k, s in enumerate((1.0, -1.0))]
    lo, hi = min(b[:, 1].min() for b in banks) - 0.5, max(b[:, 1].max() for b in banks) + 0.5
    corners = np.array([[0.0, lo], [length_nm, lo], [length_nm, hi], [0.0, hi], [0.0, lo]])
    polylines = [*banks, corners]
    segments = np.vstack([np.hstack([p[:-1], p[1:]]) for p in polylines])
    return segments, centre
