"""The five reward terms (Eq. 18-22) and their sum (Eq. 23), batched (B, N): every ship gets its own.

Read as follows (docs/model.md, "Rewards (Eq. 18–23)", gives the reasons):

- Eq. 18, ending: r_collision when the nearest obstacle (land, chart edge or ship centre) is within d_collision, else
  r_goal when the goal is within d_goal, else 0. A collision on the step the goal is reached counts as a collision.
- Eq. 19, guided: β (d_t − d_{t−1}), d the distance to the goal (nm); β < 0, so closing on the goal is rewarded.
  Not in the paper, off by default: while no TS is in the action area, κ (cos ψ_e − 1) is added, ψ_e the heading
  error to the goal, so that the course is held until the action area says to act (§2.2: "premature action makes
  little sense"; docs/model.md, "Course keeping").
- Eq. 20, COLREGs, per ship from the judgement of each TS (``Compliance``): 0 if any TS is inside the domain
  (immediate danger); else γ_h / max(d_t, d_goal) if no TS is in the action area; else γ · d_t · (n_compliant −
  n_violating) / (n_compliant + n_violating) over the TSs in the action area, which for one TS is +γ d_t when compliant
  and −γ d_t when not (the printed cases have the two labels swapped, "contrary to" getting the reward). The floor
  d_goal keeps γ_h / d_t finite on the step the goal is reached. Not in the paper, off by default: the violating TSs
  weighed by γ_v instead of γ: d_t (γ n_compliant − γ_v n_violating) / (n_compliant + n_violating); and the course
  authority's charge for overriding the ship's rudder, taken off (``CourseAuthorityConfig.override_penalty``).
- Eq. 21, domain: ζ exp(Σ_i (r_θi − ξ_i)² / s) over the lines with ξ_i < r_θi, 0 when none; ζ < 0 makes it a penalty
  that deepens with the violation. The printed exponent also carries a factor of the goal distance, which would make
  the penalty grow exponentially with distance from the goal (e^18 for a deep violation 8 nm out), against the text
  ("proportional to the cumulative length of violation"): it is dropped. s = 4 nm² as printed. Not in the paper,
  off by default: land closer than c adds ζ_land (c − d_land) / (c − d_collision), a penalty that grows linearly
  to ζ_land at d_collision, since with s = 4 nm² the printed term is the same for land 0.3 nm off and for land
  0.14 nm off (docs/model.md, "Land clearance").
- Eq. 22, path: −η m / η_h, m the steps since the start or the last goal reached, and 0 on the step the goal is reached.

Inactive ships (ended agents) get 0 in every term.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numba
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.sensing.encounter import Compliance
from marine_marl.units import NM


class RewardConfig(BaseModel):
    """Weights of Eq. 18-22; defaults are Table 2's. d_collision and d_goal are the scenario's
    (``collision_distance_nm``, ``goal_distance_nm``)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    r_collision: float = Field(-2000.0, description="Collision penalty (Eq. 18).")
    r_goal: float = Field(5000.0, description="Goal reward (Eq. 18).")
    beta: float = Field(-0.35, description="Guided reward weight β (Eq. 19), per distance unit.")
    guided_distance_unit: Literal["nm", "m"] = Field(
        "m", description="Unit of the distances in Eq. 19 (docs/model.md: in nm the term is too small to guide)."
    )
    gamma: float = Field(6.0, description="COLREGs reward weight γ (Eq. 20), per nm.")
    gamma_violation: float | None = Field(
        None,
        description="γ_v: Eq. 20's weight of the violating TSs, per nm, where it differs from γ (not in the paper; "
        "none: γ). With γ_v > γ a breach costs more than keeping the rule pays, so that the term does not pay for "
        'lingering in an encounter (docs/model.md, "Rewards (Eq. 18–23)").',
    )
    gamma_h: float = Field(2.0, description="COLREGs reward hyperparameter γ_h (Eq. 20), nm.")
    zeta: float = Field(-3.5, description="Ship domain reward weight ζ (Eq. 21; ξ in Table 2).")
    domain_depth_scale_nm2: float = Field(
        4.0, gt=0.0, description="Divisor of the summed squared violation depths (Eq. 21), nm²."
    )
    course_keeping: float = Field(
        0.0,
        ge=0.0,
        description="κ: weight of κ (cos ψ_e − 1) in the guided reward "
        "while no TS is in the action area (not in the paper; 0 turns it off).",
    )
    land_clearance_nm: float = Field(
        0.0,
        ge=0.0,
        description="c: land nearer than this adds a penalty to Eq. 21's term (not in the paper; 0 turns it off), nm.",
    )
    zeta_land: float = Field(
        -20.0, le=0.0, description="ζ_land: that penalty with the land at d_collision; it falls linearly to 0 at c."
    )
    eta: float = Field(0.008, description="Path optimisation weight η (Eq. 22).")
    eta_h: float = Field(5.0, gt=0.0, description="Path optimisation hyperparameter η_h (Eq. 22).")


@dataclass(eq=False)
class RewardTerms:
    """Each term of Eq. 23 and the total, (B, N); the env reports each per agent in ``infos``."""

    ending: np.ndarray
    guided: np.ndarray
    colregs: np.ndarray
    domain: np.ndarray
    path: np.ndarray
    total: np.ndarray


def compute_rewards(
    d_obstacle_nm: np.ndarray,
    land_nm: np.ndarray,
    d_to_go_nm: np.ndarray,
    prev_d_to_go_nm: np.ndarray,
    steps: np.ndarray,
    radar_nm: np.ndarray,
    domain_radii: np.ndarray,
    compliance: np.ndarray,
    active: np.ndarray,
    heading_error: np.ndarray,
    cfg: RewardConfig,
    d_collision_nm: float,
    d_goal_nm: float,
    charge: np.ndarray | None = None,
) -> RewardTerms:
    """All of Eq. 18-23 for every ship, (B, N) each. Distances in nm; ``land_nm`` (B, N) the land part of
    ``d_obstacle_nm``, exact up to at least ``cfg.land_clearance_nm``; ``steps`` (B, N) is m of Eq. 22; ``radar_nm``
    and ``domain_radii`` (B, N, n) are ξ_i and r_θi; ``compliance`` (B, N, N) the ``Compliance`` of each observer
    toward each TS (``EncounterReport.compliance``); ``heading_error`` (B, N) ψ_e, rad. ``d_collision_nm`` and
    ``d_goal_nm`` are Eq. 18's distances (the scenario's); d_goal is also the floor of Eq. 20's γ_h / d. ``charge``
    (B, N), if given, is taken off Eq. 20's term (the course authority's ``override_penalty``)."""
    f64 = np.float64
    shape = np.shape(d_to_go_nm)
    out = np.empty((6, *shape))
    _reward_kernel(
        *[np.ascontiguousarray(a, f64) for a in (d_obstacle_nm, land_nm, d_to_go_nm, prev_d_to_go_nm)],
        np.ascontiguousarray(steps, np.int64),
        *[np.ascontiguousarray(a, f64) for a in (radar_nm, domain_radii)],
        np.ascontiguousarray(compliance, np.int8),
        np.ascontiguousarray(active, np.bool_),
        np.ascontiguousarray(heading_error, f64),
        np.zeros(shape) if charge is None else np.ascontiguousarray(charge, f64),
        *reward_constants(cfg, d_collision_nm, d_goal_nm),
        out,
    )
    return RewardTerms(*out)


@lru_cache(maxsize=16)
def reward_constants(cfg: RewardConfig, d_collision_nm: float, d_goal_nm: float) -> tuple:
    """The kernel's settings after its arrays (``rewards_env``), in its units."""
    beta = cfg.beta * (NM if cfg.guided_distance_unit == "m" else 1.0)  # Eq. 19 with d in the chosen unit
    return (
        cfg.r_collision,
        cfg.r_goal,
        d_collision_nm,
        d_goal_nm,
        beta,
        cfg.course_keeping,
        cfg.gamma,
        cfg.gamma if cfg.gamma_violation is None else cfg.gamma_violation,
        cfg.gamma_h,
        cfg.zeta,
        cfg.domain_depth_scale_nm2,
        cfg.land_clearance_nm,
        cfg.zeta_land,
        cfg.eta,
        cfg.eta_h,
    )


@numba.njit(cache=True)
def _reward_kernel(*args):
    for b in range(args[0].shape[0]):
        rewards_env(b, *args)


@numba.njit(cache=True)
def rewards_env(
    b,
    d_obs,
    land,
    d_goal,
    prev_d_goal,
    steps,
    radar,
    radii,
    compliance,
    active,
    heading_error,
    charge,
    r_collision,
    r_goal,
    d_collision,
    goal_radius,
    beta,
    kappa,
    gamma,
    gamma_v,
    gamma_h,
    zeta,
    depth_scale,
    clearance,
    zeta_land,
    eta,
    eta_h,
    out,
):
    """Eq. 18-23 for the ships of env ``b`` into ``out[:, b]`` (a compiled pass calls it per env)."""
    N = d_goal.shape[1]
    for i in range(N):
        if not active[b, i]:
            out[:, b, i] = 0.0
            continue
        d = d_goal[b, i]
        # Eq. 18: a collision takes precedence over reaching the goal.
        collided = d_obs[b, i] <= d_collision
        reached = d <= goal_radius and not collided
        ending = r_collision if collided else (r_goal if reached else 0.0)
        # Eq. 19: β < 0 and d_t − d_{t−1} < 0 when closing on the goal.
        guided = beta * (d - prev_d_goal[b, i])
        # Eq. 20 over the TSs in the action area.
        n_ok = n_bad = 0
        danger = False
        for j in range(N):
            n_ok += compliance[b, i, j] == Compliance.COMPLIANT
            n_bad += compliance[b, i, j] == Compliance.VIOLATION
            danger |= compliance[b, i, j] == Compliance.IMMEDIATE_DANGER
        if danger:
            colregs = 0.0
        elif n_ok + n_bad == 0:
            colregs = gamma_h / max(d, goal_radius)
            guided += kappa * (np.cos(heading_error[b, i]) - 1.0)  # course keeping, off at κ = 0
        else:
            colregs = d * (gamma * n_ok - gamma_v * n_bad) / (n_ok + n_bad)
        colregs -= charge[b, i]
        # Eq. 21: the summed squared depth of the lines inside the domain.
        squares = 0.0
        violated = False
        for m in range(radar.shape[2]):
            depth = radii[b, i, m] - radar[b, i, m]
            if depth > 0.0:
                squares += depth * depth
                violated = True
        domain = zeta * np.exp(squares / depth_scale) if violated else 0.0
        if land[b, i] < clearance:  # land clearance, off at c = 0 (World checks c > d_collision)
            domain += zeta_land * min(1.0, (clearance - land[b, i]) / (clearance - d_collision))
        # Eq. 22
        path = 0.0 if reached else -eta * steps[b, i] / eta_h
        out[0, b, i], out[1, b, i], out[2, b, i], out[3, b, i], out[4, b, i] = ending, guided, colregs, domain, path
        out[5, b, i] = ending + guided + colregs + domain + path
