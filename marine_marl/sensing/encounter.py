"""Encounters between every ordered ship pair (B, N, N): geometry, CPA/TCPA, the COLREGs situation (Rules 13-17), the
action area (Eq. 2), immediate danger, and a per-step judgement of the observer's behaviour (docs/model.md, "COLREGs
judgement").

Pair [b, i, j] is seen from ship i (the observer, "OS") looking at ship j ("TS"). Bearings are relative, clockwise from
the observer's bow, in [-π, π): positive is starboard.

Situation (any range, only while the pair closes, TCPA > 0; else NONE), first match wins:

- HEAD_ON (Rule 14): each ship sees the other within ±``head_on_bearing_deg`` of her bow (Rule 14(b): "ahead or nearly
  ahead", her masthead lights in a line). Course difference is then reciprocal within twice that.
- OVERTAKING (Rule 13): the observer is more than ``abaft_beam_deg`` abaft the TS's beam (|bearing from the TS| >
  112.5°).
- BEING_OVERTAKEN (Rule 13, the stand-on side): the TS is more than ``abaft_beam_deg`` abaft the observer's beam.
- CROSSING_GIVE_WAY (Rule 15): otherwise, the TS on the starboard side (bearing ≥ 0, dead ahead included).
- CROSSING_STAND_ON (Rule 15/17): otherwise, the TS to port.

Headings here are courses: the World passes each ship's mean heading over ``course_window_s`` (20 s), so that a
ship yawing to and fro about a steady course is judged by that course, as Rule 17 ("keep her course") means.

Encounter: the situation is judged when the TS enters the action area (§2.4) and then held, with the observer's heading
and speed at that moment, until the TS leaves the action area or the pair stops closing. Holding it matters: a give-way
alteration to starboard moves a head-on TS onto the port bow, which read afresh would be a stand-on crossing. With
``classify_at: risk`` the type is instead the geometry's when risk of collision first arose (a predicted CPA under
``safe_cpa_nm`` at most ``risk_tcpa_s`` ahead, often before the action area), held until the pair is past and clear
(opening and ``clear_range_nm`` apart): a ship that yaws on approach no longer turns a head-on meeting into a crossing.

Compliance, per pair and step, while the TS is in the action area: IMMEDIATE_DANGER when it is inside the observer's
domain (Rule 2/8 departure: not judged); else COMPLIANT when the predicted CPA is at least ``safe_cpa_nm`` (no risk of
collision, no duty) or the encounter's rule holds, VIOLATION otherwise. With ``risk_motion: held`` that CPA is the one
of the course and speed the observer held when the encounter began, from where she is now, and so is the closing that
holds the encounter: turning away as the stand-on ship, or to port head-on, then buys no freedom from the rule (by
the CPA or by no longer closing) until her new position alone clears the TS.

The rules, with "altered" measured from the heading held at the encounter's start (+ to starboard). A turn under way
does not count until it has made a readily apparent alteration (Rule 8(b)): credited by yaw rate, a policy that swings
its heading to and fro earns compliance while holding its course on average.

- HEAD_ON: altered ≥ ``alteration_deg`` to starboard.
- CROSSING_GIVE_WAY: (altered ≥ ``alteration_deg`` to starboard or slowed by ``speed_reduction_frac``) and not going
  to pass ahead of the TS (at the CPA the observer is not in front of her beam).
- OVERTAKING: altered ≥ ``alteration_deg`` either way, or slowed (Rule 13 names no side).
- BEING_OVERTAKEN, CROSSING_STAND_ON (Rule 17): heading within ``stand_on_course_deg`` and speed within
  ``stand_on_speed_kn`` of those at the encounter's start; once the time to the CPA (of the held motion with
  ``risk_motion: held``) is at most ``stand_on_late_tcpa_s``, free to act, in a crossing not to port.
- NONE (a TS in the action area that no rule concerns): COMPLIANT.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from enum import IntEnum
from functools import lru_cache
from typing import Literal

import numba
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from marine_marl.sensing.action_area import ActionAreaConfig


class Encounter(IntEnum):
    """COLREGs situation of a pair from the observer's side (``situation`` and ``encounter`` arrays)."""

    NONE = 0
    HEAD_ON = 1
    OVERTAKING = 2  # the observer overtakes: she keeps out of the way
    BEING_OVERTAKEN = 3  # the TS overtakes: the observer stands on
    CROSSING_GIVE_WAY = 4
    CROSSING_STAND_ON = 5


class Compliance(IntEnum):
    """Per-step judgement of the observer in an encounter (``compliance`` array); selects the case of Eq. 20."""

    NOT_APPLICABLE = 0  # the TS is outside the action area (or a ship is inactive)
    COMPLIANT = 1
    VIOLATION = 2
    IMMEDIATE_DANGER = 3  # the TS is inside the observer's domain


class EncounterConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    head_on_bearing_deg: float = Field(
        6.0, gt=0.0, lt=90.0, description="Head-on: each ship within this of the other's bow, deg."
    )
    abaft_beam_deg: float = Field(
        22.5, ge=0.0, lt=90.0, description="Overtaking: more than this abaft the beam, deg (Rule 13)."
    )
    alteration_deg: float = Field(30.0, gt=0.0, description="A readily apparent course alteration, deg (Rule 8(b)).")
    speed_reduction_frac: float = Field(
        0.5, gt=0.0, le=1.0, description="Give-way: slowing by this fraction of the start speed is an action."
    )
    stand_on_course_deg: float = Field(5.0, gt=0.0, description="Stand-on: heading kept within this, deg.")
    stand_on_speed_kn: float = Field(1.0, gt=0.0, description="Stand-on: speed kept within this, kn.")
    stand_on_late_tcpa_s: float = Field(
        0.0,
        ge=0.0,
        description="Stand-on: with the risk still there this near the CPA (time to it at most this, s) she is free "
        "to act, in a crossing not to port (Rule 17(a)(ii), (c)); 0: only immediate danger frees her. The judge's "
        "early_tcpa_s is 180 s.",
    )
    safe_cpa_nm: float = Field(
        1.0,
        gt=0.0,
        description="Predicted CPA with no risk of collision, nm: above Table "
        "3's crossing (0.8 nm, where the OS still gives way).",
    )
    risk_motion: Literal["present", "held"] = Field(
        "present",
        description="The motion whose predicted CPA, at least safe_cpa_nm, frees the observer from the encounter's "
        "rule: her present one, or the one she held when the encounter began ('held': a departure from the rule that "
        'opens the CPA is not paid as compliance; docs/model.md, "No risk, no duty").',
    )
    classify_at: Literal["action_area", "risk"] = Field(
        "action_area",
        description="When a pair's encounter type is fixed: action_area, by the geometry as the TS enters the action "
        "area (§2.2); risk, by the geometry when risk of collision first arose (a predicted CPA under safe_cpa_nm at "
        "most risk_tcpa_s ahead), held until the pair is past and clear, as the COLREGs judge fixes it (docs/model.md, "
        '"Typed at the onset of risk").',
    )
    risk_tcpa_s: float = Field(
        1200.0, gt=0.0, description="With classify_at risk: risk of collision looks this far ahead, s (the judge's)."
    )
    clear_range_nm: float = Field(
        2.0, gt=0.0, description="With classify_at risk: past and clear, opening and this far apart, nm (the judge's)."
    )
    course_window_s: float = Field(
        20.0,
        ge=0.0,
        description="The course judged is the mean heading over this "
        "long, s (the World keeps it; 0: the heading itself).",
    )
    multi_ship_min: int = Field(2, ge=2, description="TSs in the action area that make a multi-ship encounter.")
    still_speed_kn: float = Field(
        1e-9, gt=0.0, description="Relative speeds below this count as zero: TCPA 0, DCPA the range."
    )


@dataclass(eq=False)
class EncounterState:
    """What the judgement carries between steps, per pair (B, N, N). Reset an env's part when it resets."""

    encounter: np.ndarray  # int8 Encounter held since the TS entered the action area
    start_heading: np.ndarray  # float64 observer heading when it began, compass rad
    start_speed: np.ndarray  # float64 observer speed when it began, kn
    onset: np.ndarray  # int8 Encounter of the geometry when the pair's risk arose (classify_at risk), NONE without

    @classmethod
    def zeros(cls, n_envs: int, n_ships: int) -> EncounterState:
        shape = (n_envs, n_ships, n_ships)
        return cls(np.zeros(shape, np.int8), np.zeros(shape), np.zeros(shape), np.zeros(shape, np.int8))

    def reset(self, envs) -> None:
        """Forget the encounters of the envs selected by ``envs`` (a (B,) bool mask or indices)."""
        self.encounter[envs] = Encounter.NONE
        self.onset[envs] = Encounter.NONE


@dataclass(eq=False)
class EncounterReport:
    """One step's assessment. (B, N, N) arrays are pair [b, observer, target]; the diagonal is empty."""

    range_nm: np.ndarray
    rel_bearing: np.ndarray  # rad, clockwise from the observer's bow, [-π, π)
    course_diff: np.ndarray  # TS heading − observer heading, rad, [-π, π)
    dcpa_nm: np.ndarray  # distance at the closest point of approach of the present motion (the range if none)
    tcpa_s: np.ndarray  # time to it, s; negative once past it; 0 without relative motion
    action_radius_nm: np.ndarray  # r_a (Eq. 2) of the pair's relative speed
    domain_radius_nm: np.ndarray  # observer's domain polygon along the bearing to the TS (r_θi^T of Eq. 20)
    in_action_area: np.ndarray  # bool: range < r_a
    immediate_danger: np.ndarray  # bool: range ≤ domain radius toward the TS
    situation: np.ndarray  # int8 Encounter from the present geometry
    compliance: np.ndarray  # int8 Compliance
    n_in_action_area: np.ndarray  # (B, N) int64: TSs inside the observer's action area
    multi_ship: np.ndarray  # (B, N) bool: at least multi_ship_min of them
    in_danger: np.ndarray  # (B, N) bool: some TS inside the domain

    @classmethod
    def empty(cls, n_envs: int, n_ships: int) -> EncounterReport:
        pair, ship = (n_envs, n_ships, n_ships), (n_envs, n_ships)
        dtypes = {
            "in_action_area": np.bool_,
            "immediate_danger": np.bool_,
            "situation": np.int8,
            "compliance": np.int8,
            "n_in_action_area": np.int64,
            "multi_ship": np.bool_,
            "in_danger": np.bool_,
        }
        return cls(
            **{
                f.name: np.zeros(
                    ship if f.name in ("n_in_action_area", "multi_ship", "in_danger") else pair,
                    dtypes.get(f.name, np.float64),
                )
                for f in fields(cls)
            }
        )


def assess_encounters(
    pos: np.ndarray,
    vel: np.ndarray,
    heading: np.ndarray,
    active: np.ndarray,
    domain_radii: np.ndarray,
    state: EncounterState,
    cfg: EncounterConfig,
    action_area: ActionAreaConfig,
    out: EncounterReport | None = None,
    parallel: bool = False,
) -> EncounterReport:
    """Assess every pair and advance ``state`` by one step.

    ``pos`` (B, N, 2) nm; ``vel`` (B, N, 2) kn over ground, x east, y north; ``heading`` (B, N) compass rad, the
    course each ship is judged by (the World passes her mean heading over ``course_window_s``);
    ``active`` (B, N) bool; ``domain_radii`` (B, N, n) nm, each ship's domain on the radar bearings
    (``ship_domain.domain_radii``). ``parallel`` spreads the envs over numba's threads (worth it for large batches;
    results are identical).
    """
    B, N = pos.shape[:2]
    out = EncounterReport.empty(B, N) if out is None else out
    f64 = np.float64
    (_encounter_parallel if parallel else _encounter_serial)(
        *encounter_args(
            np.ascontiguousarray(pos, f64),
            np.ascontiguousarray(vel, f64),
            np.ascontiguousarray(heading, f64),
            np.ascontiguousarray(active, np.bool_),
            np.ascontiguousarray(domain_radii, f64),
            state,
            encounter_constants(cfg, action_area),
            out,
        )
    )
    return out


_REPORT_FIELDS = tuple(f.name for f in fields(EncounterReport))


def encounter_args(pos, vel, heading, active, domain_radii, state, constants, out) -> tuple:
    """The encounter kernel's arguments after the env index (``encounter_env``), from contiguous arrays of
    ``assess_encounters``' shapes and ``encounter_constants``."""
    return (
        pos,
        vel,
        heading,
        active,
        domain_radii,
        *constants,
        state.onset,
        state.encounter,
        state.start_heading,
        state.start_speed,
        *[getattr(out, name) for name in _REPORT_FIELDS],
    )


@lru_cache(maxsize=16)
def encounter_constants(cfg: EncounterConfig, action_area: ActionAreaConfig) -> tuple:
    """The kernel's settings, in its units (rad, h)."""
    deg = np.pi / 180.0
    return (
        cfg.head_on_bearing_deg * deg,
        (90.0 + cfg.abaft_beam_deg) * deg,
        cfg.alteration_deg * deg,
        cfg.speed_reduction_frac,
        cfg.stand_on_course_deg * deg,
        cfg.stand_on_speed_kn,
        cfg.safe_cpa_nm,
        cfg.risk_motion == "held",
        cfg.stand_on_late_tcpa_s,
        cfg.multi_ship_min,
        cfg.still_speed_kn,
        action_area.d_f_nm,
        action_area.nm_per_kn,
        cfg.classify_at == "risk",
        cfg.risk_tcpa_s / 3600.0,
        cfg.clear_range_nm,
    )


@numba.njit(cache=True)
def _wrap(a):
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@numba.njit(cache=True)
def _polygon_radius(radii, beta):
    """Radius of the n-gon with vertices radii[k] at bearing k·Δ, along bearing beta (rad)."""
    n = radii.shape[0]
    spacing = 2.0 * np.pi / n
    b = beta % (2.0 * np.pi)
    k = min(int(b / spacing), n - 1)
    phi = b - k * spacing
    r0, r1 = radii[k], radii[(k + 1) % n]
    return r0 * r1 * np.sin(spacing) / (r0 * np.sin(phi) + r1 * np.sin(spacing - phi))


@numba.njit(cache=True)
def classify_situation(beta_ts, beta_os, closing, head_on, abaft):
    """Encounter code from the TS's bearing off the observer's bow and the observer's off the TS's bow (rad);
    ``head_on`` and ``abaft`` are the thresholds in rad (the latter 90° plus the abaft-beam angle)."""
    if not closing:
        return Encounter.NONE
    if abs(beta_ts) <= head_on and abs(beta_os) <= head_on:
        return Encounter.HEAD_ON
    if abs(beta_os) > abaft:
        return Encounter.OVERTAKING
    if abs(beta_ts) > abaft:
        return Encounter.BEING_OVERTAKEN
    return Encounter.CROSSING_GIVE_WAY if beta_ts >= 0.0 else Encounter.CROSSING_STAND_ON


@numba.njit(cache=True)
def _rule_holds(enc, altered, speed, start_speed, passes_ahead, alteration, slow_frac, hold_course, hold_speed, late):
    slowed = speed <= (1.0 - slow_frac) * start_speed
    if enc == Encounter.HEAD_ON:
        return altered >= alteration
    if enc == Encounter.CROSSING_GIVE_WAY:
        return (altered >= alteration or slowed) and not passes_ahead
    if enc == Encounter.OVERTAKING:
        return abs(altered) >= alteration or slowed
    if enc == Encounter.BEING_OVERTAKEN or enc == Encounter.CROSSING_STAND_ON:
        if late:  # free to act, in a crossing not to port (Rule 17(a)(ii), (c))
            return not (enc == Encounter.CROSSING_STAND_ON and altered < -hold_course)
        return abs(altered) <= hold_course and abs(speed - start_speed) <= hold_speed
    return True


@numba.njit(cache=True)
def _held_cpa(rx, ry, vel_ts, heading0, speed0, still_kn):
    """Predicted CPA (nm) and time to it (h) of the TS at (rx, ry) nm and velocity ``vel_ts`` (kn) had the observer
    kept the course and speed she held when the encounter began; the present range, at 0 h, once that motion no longer
    closes."""
    wx, wy = vel_ts[0] - speed0 * np.sin(heading0), vel_ts[1] - speed0 * np.cos(heading0)
    w2 = wx * wx + wy * wy
    t_h = max(-(rx * wx + ry * wy) / w2, 0.0) if w2 > still_kn * still_kn else 0.0
    return np.sqrt((rx + wx * t_h) ** 2 + (ry + wy * t_h) ** 2), t_h


@numba.njit(cache=True)
def _encounter_serial(*args):
    for b in range(args[0].shape[0]):
        encounter_env(b, *args)


@numba.njit(cache=True, parallel=True)
def _encounter_parallel(*args):
    # environments are independent, so threads change nothing in the result
    for b in numba.prange(args[0].shape[0]):
        encounter_env(b, *args)


@numba.njit(cache=True)
def encounter_env(
    b,
    pos,
    vel,
    heading,
    active,
    domain_radii,
    head_on,
    abaft,
    alteration,
    slow_frac,
    hold_course,
    hold_speed,
    safe_cpa,
    held_risk,
    late_s,
    multi_min,
    still_kn,
    d_f,
    nm_per_kn,
    at_risk,
    risk_h,
    clear_nm,
    st_onset,
    st_enc,
    st_heading,
    st_speed,
    rng,
    rel_bearing,
    course_diff,
    dcpa,
    tcpa,
    r_action,
    r_domain,
    in_area,
    danger,
    situation,
    compliance,
    n_in_area,
    multi,
    in_danger,
):
    """Every pair of env ``b``: the report's arrays and the state's, for ``encounter_args`` (a compiled pass calls it
    per env)."""
    N = pos.shape[1]
    for i in range(N):
        count = 0
        any_danger = False
        speed_i = np.sqrt(vel[b, i, 0] ** 2 + vel[b, i, 1] ** 2)
        for j in range(N):
            if j == i:
                rng[b, i, j] = rel_bearing[b, i, j] = course_diff[b, i, j] = dcpa[b, i, j] = 0.0
                tcpa[b, i, j] = r_action[b, i, j] = r_domain[b, i, j] = 0.0
                in_area[b, i, j] = danger[b, i, j] = False
                situation[b, i, j] = st_enc[b, i, j] = Encounter.NONE
                compliance[b, i, j] = Compliance.NOT_APPLICABLE
                continue
            rx, ry = pos[b, j, 0] - pos[b, i, 0], pos[b, j, 1] - pos[b, i, 1]
            wx, wy = vel[b, j, 0] - vel[b, i, 0], vel[b, j, 1] - vel[b, i, 1]
            d = np.sqrt(rx * rx + ry * ry)
            w2 = wx * wx + wy * wy
            t_h = -(rx * wx + ry * wy) / w2 if w2 > still_kn * still_kn else 0.0  # hours
            cx, cy = rx + wx * t_h, ry + wy * t_h  # TS relative to the observer at the CPA
            bearing = np.arctan2(rx, ry)
            beta_ts = _wrap(bearing - heading[b, i])
            beta_os = _wrap(bearing + np.pi - heading[b, j])
            rng[b, i, j] = d
            rel_bearing[b, i, j] = beta_ts
            course_diff[b, i, j] = _wrap(heading[b, j] - heading[b, i])
            dcpa[b, i, j] = np.sqrt(cx * cx + cy * cy)
            tcpa[b, i, j] = t_h * 3600.0
            r_action[b, i, j] = d_f + nm_per_kn * np.sqrt(w2)
            r_domain[b, i, j] = _polygon_radius(domain_radii[b, i], beta_ts)
            both = active[b, i] and active[b, j]
            inside = both and d < r_action[b, i, j]
            close = both and d <= r_domain[b, i, j]
            in_area[b, i, j] = inside
            danger[b, i, j] = close
            geo = classify_situation(beta_ts, beta_os, t_h > 0.0, head_on, abaft)
            situation[b, i, j] = geo
            if at_risk:  # the type of the risk's onset, held until past and clear or a ship's end
                if not both or (t_h <= 0.0 and d >= clear_nm):
                    st_onset[b, i, j] = Encounter.NONE
                elif st_onset[b, i, j] == Encounter.NONE and 0.0 < t_h <= risk_h and dcpa[b, i, j] < safe_cpa:
                    st_onset[b, i, j] = geo
            # The CPA that frees her, and its time: of the present motion, or of the held one (risk_motion).
            d_risk, t_risk = dcpa[b, i, j], t_h
            if held_risk and st_enc[b, i, j] != Encounter.NONE:
                d_risk, t_risk = _held_cpa(rx, ry, vel[b, j], st_heading[b, i, j], st_speed[b, i, j], still_kn)
            # Hold the encounter from entry to the action area until the TS leaves it or the pair stops closing.
            if not inside or t_risk <= 0.0:
                st_enc[b, i, j] = Encounter.NONE
            elif st_enc[b, i, j] == Encounter.NONE and geo != Encounter.NONE:
                st_enc[b, i, j] = geo
                if at_risk and st_onset[b, i, j] != Encounter.NONE:
                    st_enc[b, i, j] = st_onset[b, i, j]
                st_heading[b, i, j] = heading[b, i]
                st_speed[b, i, j] = speed_i
            if not inside:
                compliance[b, i, j] = Compliance.NOT_APPLICABLE
            elif close:
                compliance[b, i, j] = Compliance.IMMEDIATE_DANGER
            else:
                # At the CPA, is the observer in front of the TS's beam? (-c is the observer relative to the TS.)
                passes_ahead = -(cx * np.sin(heading[b, j]) + cy * np.cos(heading[b, j])) > 0.0
                ok = d_risk >= safe_cpa or _rule_holds(
                    st_enc[b, i, j],
                    _wrap(heading[b, i] - st_heading[b, i, j]),
                    speed_i,
                    st_speed[b, i, j],
                    passes_ahead,
                    alteration,
                    slow_frac,
                    hold_course,
                    hold_speed,
                    t_risk * 3600.0 <= late_s,
                )
                compliance[b, i, j] = Compliance.COMPLIANT if ok else Compliance.VIOLATION
            count += inside
            any_danger |= close
        n_in_area[b, i] = count
        multi[b, i] = count >= multi_min
        in_danger[b, i] = any_danger
