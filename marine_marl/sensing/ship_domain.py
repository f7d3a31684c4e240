"""The ship domain (Eq. 1) as an n-gon: r_θi = α_θi · L · g_θi(v), one vertex on each radar line.

Shape: Wang's quaternion ship domain (QSD). Four radii, fore, starboard, port and aft, joined quadrant by quadrant by
(|x| / R_x)^(2/k) + (|y| / R_y)^(2/k) = 1, x forward and y to starboard; k = 1 gives quarter-ellipses (k = 2, a
rhombus).

Size (docs/model.md, "Ship domain (Eq. 1)"). Wang's regressions of the radii on advance and tactical diameter give
1.4-47 m for the 7 m USV, far inside d_collision (0.136 nm = 252 m), and over 0-20 kn they span a factor 33 between the
smallest and the largest radius, while the domain must fit between d_collision and the smallest action area (D_f). So
the radii here are ours, in ship lengths: at rest every radius sits just outside d_collision (α from 40 L aft to 42 L
fore: 0.151 to 0.159 nm) and each grows with speed as g(v) = 1 + κ (v / v_ref)^p, keeping Wang's exponents (advance ∝
v^0.3591 fore and aft, tactical diameter ∝ v^0.5441 on the beams), up to 0.48 nm fore at 20 kn, half of D_f. The order
fore > starboard > port > aft holds at every speed. ``domain_extent`` gives the bounds for a check at start-up."""

from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.units import NM


class DomainConfig(BaseModel):
    """Per quadrant: α (stationary radius, ship lengths), κ (growth at v_ref), p (speed exponent)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    alpha_fore: float = Field(42.0, gt=0.0, description="Stationary fore radius, ship lengths.")
    alpha_starboard: float = Field(41.0, gt=0.0, description="Stationary starboard radius, ship lengths.")
    alpha_port: float = Field(40.5, gt=0.0, description="Stationary port radius, ship lengths.")
    alpha_aft: float = Field(40.0, gt=0.0, description="Stationary aft radius, ship lengths.")
    kappa_fore: float = Field(2.0, ge=0.0, description="Fore growth: g = 1 + κ at v_ref.")
    kappa_starboard: float = Field(1.0, ge=0.0, description="Starboard growth at v_ref.")
    kappa_port: float = Field(0.7, ge=0.0, description="Port growth at v_ref.")
    kappa_aft: float = Field(0.25, ge=0.0, description="Aft growth at v_ref.")
    p_fore_aft: float = Field(0.3591, gt=0.0, description="Speed exponent fore and aft (Wang: advance ∝ v^0.3591).")
    p_beam: float = Field(
        0.5441, gt=0.0, description="Speed exponent on the beams (Wang: tactical diameter ∝ v^0.5441)."
    )
    v_ref_kn: float = Field(20.0, gt=0.0, description="Reference speed of κ, kn (Table 1 maximum speed).")
    shape_k: float = Field(1.0, gt=0.0, description="QSD shape index k: 1 quarter-ellipses, 2 rhombus.")


def quadrant_radii(speed_kn, length_m, cfg: DomainConfig) -> np.ndarray:
    """(..., 4) radii [fore, starboard, port, aft] in nm at speed ``speed_kn`` (astern counts as its magnitude)."""
    v, length, shape = _flat_ships(speed_kn, length_m)
    out = np.empty((len(v), 4))
    _quadrant_kernel(v, length, _coefficients(cfg), cfg.v_ref_kn, out)
    return out.reshape(shape + (4,))


def domain_radii(speed_kn, length_m, bearings: np.ndarray, cfg: DomainConfig) -> np.ndarray:
    """r_θi (nm), shape (..., n): the domain's radius along each relative bearing (rad, clockwise from the bow).

    ``speed_kn`` and ``length_m`` broadcast, e.g. (B, N) each; ``bearings`` is the radar's (n,).
    """
    return DomainLines(cfg, bearings).radii(speed_kn, length_m)


class DomainLines:
    """The domain of ``cfg`` along a fixed set of line ``bearings`` (rad, clockwise from the bow): its line tables
    computed once, its radii per step."""

    def __init__(self, cfg: DomainConfig, bearings: np.ndarray):
        bearings = np.asarray(bearings, dtype=np.float64)
        self.n_lines = len(bearings)
        self.tables = _line_tables(cfg, bearings.tobytes())  # the kernels' arguments after a ship's speed and length

    def radii(self, speed_kn, length_m) -> np.ndarray:
        """r_θi (nm), shape (..., n) for ``speed_kn`` and ``length_m`` broadcast together (``domain_radii``)."""
        v, length, shape = _flat_ships(speed_kn, length_m)
        out = np.empty((len(v), self.n_lines))
        _domain_kernel(v, length, *self.tables, out)
        return out.reshape(shape + (self.n_lines,))


@lru_cache(maxsize=64)
def _line_tables(cfg: DomainConfig, bearings_bytes: bytes) -> tuple:
    """What the kernel needs per config and line set, computed once: the quadrant coefficients; per line, which
    quadrant radii bound it (fore or aft, starboard or port) and its |cos|^e, |sin|^e weights; and e."""
    bearings = np.frombuffer(bearings_bytes, dtype=np.float64)
    e = 2.0 / cfg.shape_k
    c, s = np.cos(bearings), np.sin(bearings)
    return (
        _coefficients(cfg),
        cfg.v_ref_kn,
        np.where(c >= 0.0, 0, 3),
        np.where(s >= 0.0, 1, 2),
        np.abs(c) ** e,
        np.abs(s) ** e,
        e,
    )


def _flat_ships(speed_kn, length_m) -> tuple[np.ndarray, np.ndarray, tuple]:
    """Speeds and lengths broadcast together and flattened, and their common shape."""
    v, length = np.asarray(speed_kn, dtype=np.float64), np.asarray(length_m, dtype=np.float64)
    if v.shape != length.shape:
        v, length = np.broadcast_arrays(v, length)
    return np.ascontiguousarray(v).reshape(-1), np.ascontiguousarray(length).reshape(-1), v.shape


def _coefficients(cfg: DomainConfig) -> np.ndarray:
    """(3, 4): α, κ and p of each quadrant [fore, starboard, port, aft]."""
    return np.array(
        [
            [cfg.alpha_fore, cfg.alpha_starboard, cfg.alpha_port, cfg.alpha_aft],
            [cfg.kappa_fore, cfg.kappa_starboard, cfg.kappa_port, cfg.kappa_aft],
            [cfg.p_fore_aft, cfg.p_beam, cfg.p_beam, cfg.p_fore_aft],
        ]
    )


@numba.njit(cache=True)
def _radius(x, length_m, coefficients, q):
    """Eq. 1 on axis q: r_q = α_q · L · (1 + κ_q x^p_q), nm, x = |v| / v_ref."""
    return coefficients[0, q] * length_m / NM * (1.0 + coefficients[1, q] * x ** coefficients[2, q])


@numba.njit(cache=True)
def _quadrant_kernel(v, length_m, coefficients, v_ref, out):
    for k in range(v.shape[0]):
        for q in range(4):
            out[k, q] = _radius(abs(v[k]) / v_ref, length_m[k], coefficients, q)


@numba.njit(cache=True)
def _domain_kernel(v, length_m, coefficients, v_ref, along, across, cos_e, sin_e, e, out):
    for k in range(v.shape[0]):
        domain_lines_of(v[k], length_m[k], coefficients, v_ref, along, across, cos_e, sin_e, e, out[k])


@numba.njit(cache=True)
def domain_lines_of(v, length_m, coefficients, v_ref, along, across, cos_e, sin_e, e, out):
    """One ship's radii on the lines into ``out`` (n,); the arguments after ``length_m`` are ``DomainLines.tables``
    (a compiled pass calls it per ship)."""
    x = abs(v) / v_ref
    r = (  # R_q^-e of the four axes, a tuple: no allocation in the threads
        _radius(x, length_m, coefficients, 0) ** -e,
        _radius(x, length_m, coefficients, 1) ** -e,
        _radius(x, length_m, coefficients, 2) ** -e,
        _radius(x, length_m, coefficients, 3) ** -e,
    )
    for m in range(out.shape[0]):
        # On (|x|/R_x)^e + (|y|/R_y)^e = 1 along the line: r^-e = |cos|^e R_x^-e + |sin|^e R_y^-e.
        total = r[along[m]] * cos_e[m] + r[across[m]] * sin_e[m]
        out[m] = 1.0 / np.sqrt(total) if e == 2.0 else total ** (-1.0 / e)  # sqrt: 4x faster than pow


def domain_violation(lengths: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Per line, how far an obstacle is inside the domain, r_θi − ξ_i where ξ_i < r_θi, else 0 (nm)."""
    return np.maximum(radii - lengths, 0.0)


def domain_extent(
    length_m: float, v_max_kn: float, bearings: np.ndarray, cfg: DomainConfig, n_speeds: int = 201
) -> tuple[float, float]:
    """(smallest, largest) radius over all lines and speeds 0..v_max_kn, nm: for checking
    d_collision < r_domain < D_f before a run."""
    r = domain_radii(np.linspace(0.0, v_max_kn, n_speeds), length_m, bearings, cfg)
    return float(r.min()), float(r.max())
