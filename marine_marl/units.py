"""Unit conversions, in one place: files and observations in nm, kn and deg, the physics in SI."""

from __future__ import annotations

import numpy as np

NM = 1852.0  # metres per nautical mile (exact, by definition)
KN = NM / 3600.0  # metres per second per knot


def kn_to_ms(v):
    return v * KN


def ms_to_kn(v):
    return v / KN


def wrap_pi(a):
    """Wrap an angle in radians to [-pi, pi)."""
    return (a + np.pi) % (2.0 * np.pi) - np.pi
