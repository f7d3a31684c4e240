"""Batched Fossen 3DOF ship motion with rudder servo, speed loop and environmental forces (Eq. 3, §2.4).

API (every array is shaped (n_envs, n_ships), SI units; the same compiled kernel serves 1 ship and thousands):

- ``ShipState``: x, y (m, east/north), psi (rad, compass: clockwise from north, wrapped to [-π, π)), u, v (m/s
  through the water, forward/starboard), r (rad/s, positive to starboard), speed_int (m, the speed loop's integral of
  u_cmd - u), delta (rad, the actual rudder angle, positive turns the bow to starboard). Fields are views of one
  (n_envs, n_ships, 8) array ``data``.
- ``vessel_params(types, n_envs)``: per-ship parameter rows, (n_envs, n_ships, N_PARAMS); types may mix.
- ``weather_array(disturbances, n_envs, seed)`` (from ``disturbances``): per-environment weather rows.
- ``step(state, params, rudder_cmd, speed_cmd, t, dt, weather, moving=None)``: advance ``state`` in place by one
  decision interval dt (s) from time t (s), with RK4 substeps of at most ``max_substep`` (MAX_SUBSTEP_S = 0.25 s).
  rudder_cmd: rad, positive to starboard, clipped to the vessel's maximum; speed_cmd: m/s through the water, clipped
  to [0, max speed]; both held over the interval, scalars broadcast. ``moving`` (bool, (n_envs, n_ships)): only these
  ships move, the others keep their state (ships out of the episode cost nothing). Same inputs give bit-identical
  outputs.
- ``advance(state, params, rudder_cmd, speed_cmd, moving, t, dt, weather, max_substep, parallel)``: ``step`` without
  its checks and broadcasting, for a caller (the World) whose arrays already have every shape.
- ``ground_velocity(state, weather)``: velocity over ground (east, north), m/s; ``velocity_over_ground`` the same as one
  (n_envs, n_ships, 2) array; ``sensed_motion`` it and the position in the sensors' nm and kn, in one pass.

Model, with ν = [u, v, r] relative to the water (a uniform current then enters the kinematics only, exactly, since
C_RB(ν)ν takes the same form in ν and in ν_r with the origin at the CG: Fossen 2021, ch. 10):
    η̇ = R(ψ) ν + [V_c; 0],   M ν̇ + C(ν) ν + D(ν) ν = τ + τ_env
M = diag(m - X_u̇, m - Y_v̇, I_z - N_ṙ) with the origin at the CG; C = C_RB + C_A (Fossen 2021, ch. 6); D(ν) ν has
linear, |u|-proportional (hull lift) and quadratic (cross-flow) terms. docs/model.md states every parameter.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache

import numba
import numpy as np
from numba import njit

from marine_marl.units import KN, NM, wrap_pi
from marine_marl.vessel.disturbances import (
    N_WEATHER,
    W_CUR_E,
    W_CUR_N,
    W_WAVE_A,
    W_WAVE_E,
    W_WAVE_K,
    W_WAVE_N,
    W_WAVE_ON,
    W_WAVE_PHASE,
    W_WAVE_W,
    W_WIND_E,
    W_WIND_N,
    W_WIND_ON,
    G,
    weather_array,
)
from marine_marl.vessel.forces import wave_force, wind_force
from marine_marl.vessel.vessel_type import VesselType

# LLVM may fuse and reorder floating-point operations: the step 1.07x faster (docs/experiments.md, "Throughput of the
# env and of training"); without nnan / ninf, a non-finite value stays visible. Still bit-identical run to run.
FAST = {"contract", "reassoc", "nsz", "arcp"}
MAX_SUBSTEP_S = 0.25  # RK4 sits at its stability limit at 0.5 s (docs/model.md, "Integration")

# State layout: the ODE part first, then the rudder, which the servo moves exactly (piecewise linear in time).
S_X, S_Y, S_PSI, S_U, S_V, S_R, S_INT, S_DELTA = range(8)
N_STATE = 8
N_ODE = 7

# Parameter row layout.
(
    P_M11,
    P_M22,
    P_M33,
    P_XU,
    P_XUU,
    P_YV,
    P_YUV,
    P_YUR,
    P_YVV,
    P_NR,
    P_NUV,
    P_NUR,
    P_NRR,
    P_RUD_K,
    P_RUD_X,
    P_RUD_MAX,
    P_RUD_RATE,
    P_U_MAX,
    P_T_AHEAD,
    P_T_ASTERN,
    P_POWER,
    P_KP,
    P_KI,
    P_SLIP,
    P_WIND_X,
    P_WIND_Y,
    P_WIND_N,
    P_LENGTH,
    P_BEAM,
    P_DRAFT,
    P_RHO,
) = range(31)
N_PARAMS = 31


def _field(i: int, doc: str) -> property:
    def get(self):
        return self.data[..., i]

    def set_(self, value):
        self.data[..., i] = value

    return property(get, set_, doc=doc)


class ShipState:
    """Positions, velocities and actuator states of (n_envs, n_ships) ships; see the module docstring for units."""

    x = _field(S_X, "East, m.")
    y = _field(S_Y, "North, m.")
    psi = _field(S_PSI, "Heading, rad, compass, in [-π, π).")
    u = _field(S_U, "Surge speed through the water, m/s.")
    v = _field(S_V, "Sway speed through the water, m/s, positive to starboard.")
    r = _field(S_R, "Yaw rate, rad/s, positive to starboard.")
    speed_int = _field(S_INT, "Speed loop integral of (u_cmd - u), m.")
    delta = _field(S_DELTA, "Actual rudder angle, rad, positive to starboard.")

    def __init__(self, data: np.ndarray):
        if data.ndim != 3 or data.shape[2] != N_STATE or data.dtype != np.float64:
            raise ValueError(f"state data must be float64 (n_envs, n_ships, {N_STATE}), got {data.dtype} {data.shape}")
        self.data = np.ascontiguousarray(data)

    @classmethod
    def create(cls, n_envs: int, n_ships: int, *, x=0.0, y=0.0, psi=0.0, u=0.0, v=0.0, r=0.0, delta=0.0):
        """Ships with the given values (scalars or arrays broadcastable to (n_envs, n_ships)).

        A ship created at u = U and then commanded U is in equilibrium: the speed loop's feed-forward supplies the
        resistance, so its integral starts at zero.
        """
        s = cls(np.zeros((n_envs, n_ships, N_STATE)))
        psi = np.asarray(psi, dtype=float)
        s.x, s.y, s.u, s.v, s.r, s.delta = x, y, u, v, r, delta
        s.psi = np.where((psi < -np.pi) | (psi >= np.pi), wrap_pi(psi), psi)  # an in-range heading stays exact
        return s

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape[:2]

    def copy(self) -> ShipState:
        return ShipState(self.data.copy())


def vessel_params(
    types: VesselType | Sequence[VesselType] | Sequence[Sequence[VesselType]], n_envs: int = 1
) -> np.ndarray:
    """Parameter rows, (n_envs, n_ships, N_PARAMS): one type for all, a type per ship, or a type per (env, ship)."""
    if isinstance(types, VesselType):
        types = [types]
    if isinstance(types[0], VesselType):
        types = [types] * n_envs
    if len(types) != n_envs:
        raise ValueError(f"types give {len(types)} environments, n_envs is {n_envs}")
    rows: dict[int, np.ndarray] = {}
    for vt in (vt for env in types for vt in env):
        if id(vt) not in rows:
            rows[id(vt)] = _param_row(vt)
    return np.array([[rows[id(vt)] for vt in env] for env in types])


def _param_row(vt: VesselType) -> np.ndarray:
    p = np.zeros(N_PARAMS)
    am, d, rud, prop, win = vt.added_mass, vt.damping, vt.rudder, vt.propulsion, vt.windage
    m = vt.mass_kg
    p[P_M11] = m - am.X_udot
    p[P_M22] = m - am.Y_vdot
    p[P_M33] = vt.yaw_inertia_kg_m2 - am.N_rdot
    p[[P_XU, P_XUU, P_YV, P_YUV, P_YUR, P_YVV, P_NR, P_NUV, P_NUR, P_NRR]] = (
        d.X_u,
        d.X_uu,
        d.Y_v,
        d.Y_uv,
        d.Y_ur,
        d.Y_vv,
        d.N_r,
        d.N_uv,
        d.N_ur,
        d.N_rr,
    )
    p[P_RUD_K] = 0.5 * vt.water_density_kg_m3 * rud.area_m2 * rud.normal_force_slope
    p[P_RUD_X] = rud.x_m
    p[P_RUD_MAX] = math.radians(vt.max_rudder_deg)
    p[P_RUD_RATE] = math.radians(rud.rate_deg_s)
    p[P_U_MAX] = vt.max_speed_ms
    p[P_T_AHEAD] = prop.bollard_thrust_n
    p[P_T_ASTERN] = prop.astern_fraction * prop.bollard_thrust_n
    p[P_POWER] = prop.efficiency * vt.power_kw * 1e3
    p[P_SLIP] = 2.0 / (vt.water_density_kg_m3 * math.pi * prop.propeller_diameter_m**2 / 4.0)
    p[P_KP] = vt.speed_loop.kp_per_s
    p[P_KI] = vt.speed_loop.ki_per_s2
    q = 0.5 * win.air_density_kg_m3
    p[P_WIND_X] = q * win.cx * win.frontal_area_m2
    p[P_WIND_Y] = q * win.cy * win.lateral_area_m2
    p[P_WIND_N] = q * win.cn * win.lateral_area_m2 * vt.length_m
    p[P_LENGTH], p[P_BEAM], p[P_DRAFT] = vt.length_m, vt.beam_m, vt.draft_m
    p[P_RHO] = vt.water_density_kg_m3
    return p


_wrap_pi = njit(cache=True)(wrap_pi)


@njit(cache=True, fastmath=FAST)
def _thrust_limit(static, power, au):
    # min(static, power/|u|), written so that u = 0 needs no division
    return power / au if au * static > power else static


@njit(cache=True, fastmath=FAST, inline="always")
def _servo(delta, cmd, max_move):
    # rate-limited steering gear: moves toward the command at the rate limit, then holds
    return delta + min(max(cmd - delta, -max_move), max_move)


@njit(cache=True, fastmath=FAST, inline="always")  # inlined: a call per stage cost ~10 % of the step
def _rhs(s, sd, cd, u_cmd, t, q, w, wave_acc, wave_drift, out):
    """ṡ for the ODE part s = [x, y, ψ, u, v, r, speed_int] at rudder angle δ (sd, cd = sin δ, cos δ), time t."""
    px, py, psi, u, v, r, z = s[0], s[1], s[2], s[3], s[4], s[5], s[6]
    sp, cp = np.sin(psi), np.cos(psi)
    ce, cn = w[W_CUR_E], w[W_CUR_N]
    # η̇ = R(ψ)ν + V_c. NED's R(ψ) (Fossen 2021, ch. 2) with north and east swapped: compass ψ in an east/north frame
    # gives [ẋ; ẏ] = [[sin ψ, cos ψ], [cos ψ, -sin ψ]] [u; v], a symmetric matrix that is its own inverse.
    out[0] = u * sp + v * cp + ce
    out[1] = u * cp - v * sp + cn
    out[2] = r

    m11, m22, m33 = q[P_M11], q[P_M22], q[P_M33]
    au = abs(u)

    # Speed loop: resistance feed-forward plus PI, thrust saturated by the static and the power limit; the
    # integral stops while the saturation holds the error (conditional-integration anti-windup).
    e = u_cmd - u
    thrust = -(q[P_XU] + q[P_XUU] * u_cmd) * u_cmd + m11 * (q[P_KP] * e + q[P_KI] * z)
    ahead = _thrust_limit(q[P_T_AHEAD], q[P_POWER], au)
    astern = -_thrust_limit(q[P_T_ASTERN], q[P_POWER], au)
    dz = e
    if thrust > ahead:
        thrust = ahead
        if e > 0.0:
            dz = 0.0
    elif thrust < astern:
        thrust = astern
        if e < 0.0:
            dz = 0.0
    out[6] = dz

    # Rudder inflow: ahead thrust adds the propeller slipstream, u_R² = u² + 2T/(ρ A_p) (momentum theory, MMG with
    # the rudder wholly in the developed slipstream); w_R = v + x_R r is the rudder's own sway.
    x_r = q[P_RUD_X]
    u_r = np.sqrt(u * u + q[P_SLIP] * thrust) if thrust > 0.0 and u >= 0.0 else u
    w_r = v + x_r * r
    # Normal force F_N = ρ A_R f_α U_R² sin α_R / 2 (Fujii) with α_R = δ + atan2(w_R, u_R), expanded so that no
    # division is needed at rest: F_N = k U_R (u_R sin δ + w_R cos δ). δ > 0 pushes the stern to port.
    fn = q[P_RUD_K] * np.sqrt(u_r * u_r + w_r * w_r) * (u_r * sd + w_r * cd)

    # M ν̇ = τ - C(ν)ν - D(ν)ν: C(ν)ν = [-m22 v r, m11 u r, (m22 - m11) u v] (CG origin).
    fx = thrust - fn * sd + m22 * v * r + (q[P_XU] + q[P_XUU] * au) * u
    fy = -fn * cd - m11 * u * r + (q[P_YV] + q[P_YUV] * au + q[P_YVV] * abs(v)) * v + q[P_YUR] * au * r
    fz = -x_r * fn * cd - (m22 - m11) * u * v + q[P_NUV] * au * v + (q[P_NR] + q[P_NUR] * au + q[P_NRR] * abs(r)) * r

    if w[W_WIND_ON] != 0.0:
        ae, an = ce - w[W_WIND_E], cn - w[W_WIND_N]  # ship over air minus ship through water, earth frame
        dx, dy, dn = wind_force(
            u + sp * ae + cp * an, v + cp * ae - sp * an, u, v, q[P_WIND_X], q[P_WIND_Y], q[P_WIND_N]
        )
        fx += dx
        fy += dy
        fz += dn
    if w[W_WAVE_ON] != 0.0:
        de, dnn = w[W_WAVE_E], w[W_WAVE_N]
        theta = w[W_WAVE_W] * t - w[W_WAVE_K] * (de * px + dnn * py) + w[W_WAVE_PHASE]
        dx, dy, dn = wave_force(
            theta,
            sp * de + cp * dnn,
            cp * de - sp * dnn,
            wave_acc,
            w[W_WAVE_K],
            wave_drift,
            m11,
            m22,
            m33,
            q[P_LENGTH],
            q[P_BEAM],
        )
        fx += dx
        fy += dy
        fz += dn

    out[3] = fx / m11
    out[4] = fy / m22
    out[5] = fz / m33


@njit(cache=True, fastmath=FAST)
def _advance_serial(state, params, weather, rudder_cmd, speed_cmd, moving, t0, h, n_sub):
    for e in range(state.shape[0]):
        _advance_env(e, state, params, weather, rudder_cmd, speed_cmd, moving, t0, h, n_sub)


@njit(cache=True, parallel=True, fastmath=FAST)
def _advance_parallel(state, params, weather, rudder_cmd, speed_cmd, moving, t0, h, n_sub):
    # environments are independent, so threads change nothing in the result
    for e in numba.prange(state.shape[0]):
        _advance_env(e, state, params, weather, rudder_cmd, speed_cmd, moving, t0, h, n_sub)


@njit(cache=True, fastmath=FAST)
def _advance_env(e, state, params, weather, rudder_cmd, speed_cmd, moving, t0, h, n_sub):
    """Every moving ship of environment ``e`` through n_sub RK4 substeps of h seconds from t0."""
    s, st, k1, k2, k3, k4 = np.empty((6, N_ODE))  # one allocation per env
    w = weather[e]
    for i in range(state.shape[1]):
        if not moving[e, i]:
            continue
        q = params[e, i]
        for j in range(N_ODE):
            s[j] = state[e, i, j]
        delta = state[e, i, S_DELTA]
        d_cmd = min(max(rudder_cmd[e, i], -q[P_RUD_MAX]), q[P_RUD_MAX])
        u_cmd = min(max(speed_cmd[e, i], 0.0), q[P_U_MAX])
        move = q[P_RUD_RATE] * h
        # the water's acceleration amplitude at mid-draft and the drift coefficient are fixed per ship and sea
        k, a = weather[e, W_WAVE_K], weather[e, W_WAVE_A]
        wave_acc = weather[e, W_WAVE_W] ** 2 * a * np.exp(-0.5 * k * q[P_DRAFT])
        kt2 = (k * q[P_DRAFT]) ** 2
        wave_drift = 0.5 * q[P_RHO] * G * a * a * (1.0 - np.exp(-0.25 * np.pi**2 * kt2 * kt2))
        s0, c0 = np.sin(delta), np.cos(delta)
        for n in range(n_sub):
            t = t0 + n * h
            # the rudder enters as a known function of time; its sines are reused once it has stopped
            d_mid = _servo(delta, d_cmd, 0.5 * move)
            d_end = _servo(delta, d_cmd, move)
            if d_end == delta:
                s1, c1, s2, c2 = s0, c0, s0, c0
            else:
                s1, c1, s2, c2 = np.sin(d_mid), np.cos(d_mid), np.sin(d_end), np.cos(d_end)
            # classic RK4
            _rhs(s, s0, c0, u_cmd, t, q, w, wave_acc, wave_drift, k1)
            for j in range(N_ODE):
                st[j] = s[j] + 0.5 * h * k1[j]
            _rhs(st, s1, c1, u_cmd, t + 0.5 * h, q, w, wave_acc, wave_drift, k2)
            for j in range(N_ODE):
                st[j] = s[j] + 0.5 * h * k2[j]
            _rhs(st, s1, c1, u_cmd, t + 0.5 * h, q, w, wave_acc, wave_drift, k3)
            for j in range(N_ODE):
                st[j] = s[j] + h * k3[j]
            _rhs(st, s2, c2, u_cmd, t + h, q, w, wave_acc, wave_drift, k4)
            for j in range(N_ODE):
                s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            delta, s0, c0 = d_end, s2, c2
        if not -np.pi <= s[S_PSI] < np.pi:  # wrap only when needed: an in-range heading stays bit-exact
            s[S_PSI] = _wrap_pi(s[S_PSI])
        for j in range(N_ODE):
            state[e, i, j] = s[j]
        state[e, i, S_DELTA] = delta


@lru_cache(maxsize=64)
def substeps(dt: float, max_substep: float = MAX_SUBSTEP_S) -> tuple[int, float]:
    """(n, h): the fewest equal substeps h ≤ max_substep that make up dt."""
    n = max(1, math.ceil(dt / max_substep - 1e-9))
    return n, dt / n


def _per_ship(value, shape, dtype) -> np.ndarray:
    """``value`` as a contiguous ``shape`` array of ``dtype``; an array that already is one passes untouched (a step of
    a few ships is mostly such plumbing)."""
    a = np.asarray(value, dtype=dtype)
    return a if a.shape == shape and a.flags.c_contiguous else np.ascontiguousarray(np.broadcast_to(a, shape))


def step(
    state: ShipState,
    params: np.ndarray,
    rudder_cmd,
    speed_cmd,
    t: float,
    dt: float,
    weather: np.ndarray | None = None,
    max_substep: float = MAX_SUBSTEP_S,
    parallel: bool = False,
    moving: np.ndarray | None = None,
) -> None:
    """Advance ``state`` in place by dt seconds from time t; see the module docstring for units and shapes.
    ``parallel`` spreads the environments over numba's threads (worth it for large batches)."""
    shape = state.shape
    if params.shape != (*shape, N_PARAMS):
        raise ValueError(f"params shape {params.shape} does not match the state's {shape}")
    if weather is None:
        weather = np.zeros((shape[0], N_WEATHER))
    elif weather.shape != (shape[0], N_WEATHER):
        raise ValueError(f"weather shape {weather.shape}, expected ({shape[0]}, {N_WEATHER})")
    moving = np.ones(shape, bool) if moving is None else _per_ship(moving, shape, np.bool_)
    rudder, speed = _per_ship(rudder_cmd, shape, np.float64), _per_ship(speed_cmd, shape, np.float64)
    advance(state, params, rudder, speed, moving, t, dt, weather, max_substep, parallel)


def advance(
    state: ShipState,
    params: np.ndarray,
    rudder_cmd: np.ndarray,
    speed_cmd: np.ndarray,
    moving: np.ndarray,
    t: float,
    dt: float,
    weather: np.ndarray,
    max_substep: float,
    parallel: bool,
) -> None:
    """``step`` without its checks, for a caller that holds every array in its shape already: the commands
    (n_envs, n_ships) float64, of any strides; ``moving`` bool and ``weather`` as ``step`` takes them."""
    n, h = substeps(dt, max_substep)
    kernel = _advance_parallel if parallel else _advance_serial  # the same numbers either way
    kernel(state.data, params, weather, rudder_cmd, speed_cmd, moving, float(t), h, n)


def velocity_over_ground(state: ShipState, weather: np.ndarray | None = None) -> np.ndarray:
    """(n_envs, n_ships, 2) velocity over ground [east, north], m/s: R(ψ)ν plus the current."""
    out = np.empty((*state.shape, 2))
    current = weather is not None
    _over_ground(state.data, weather if current else np.zeros((1, N_WEATHER)), current, out)
    return out


def ground_velocity(state: ShipState, weather: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Velocity over ground (east, north), m/s: R(ψ)ν plus the current."""
    v = velocity_over_ground(state, weather)
    return v[..., 0], v[..., 1]


def sensed_motion(state: ShipState, weather: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What the sensors read of each ship, in their units: position (n_envs, n_ships, 2) nm [east, north], heading
    (n_envs, n_ships) rad, velocity over ground (n_envs, n_ships, 2) kn and its magnitude (n_envs, n_ships) kn. One
    compiled pass: a step of a few ships is mostly such plumbing."""
    shape = state.shape
    pos, heading, vel, sog = np.empty((*shape, 2)), np.empty(shape), np.empty((*shape, 2)), np.empty(shape)
    _sensed(state.data, weather, pos, heading, vel, sog)
    return pos, heading, vel, sog


@njit(cache=True, fastmath=FAST)
def _ship_over_ground(data, weather, current, e, i):
    psi, u, v = data[e, i, S_PSI], data[e, i, S_U], data[e, i, S_V]
    sp, cp = np.sin(psi), np.cos(psi)
    ve, vn = u * sp + v * cp, u * cp - v * sp
    if current:  # without weather there is nothing to add
        ve, vn = ve + weather[e, W_CUR_E], vn + weather[e, W_CUR_N]
    return ve, vn


@njit(cache=True, fastmath=FAST)
def _over_ground(data, weather, current, out):
    for e in range(data.shape[0]):
        for i in range(data.shape[1]):
            out[e, i, 0], out[e, i, 1] = _ship_over_ground(data, weather, current, e, i)


@njit(cache=True)
def _sensed(data, weather, pos, heading, vel, sog):
    for e in range(data.shape[0]):
        sensed_env(e, data, weather, pos, heading, vel, sog)


@njit(cache=True)  # no fastmath: the unit conversions stay exact divisions
def sensed_env(e, data, weather, pos, heading, vel, sog):
    """``sensed_motion`` of environment ``e``'s ships, into its arrays (a compiled pass calls it per env)."""
    for i in range(data.shape[1]):
        ve, vn = _ship_over_ground(data, weather, True, e, i)
        pos[e, i, 0], pos[e, i, 1] = data[e, i, S_X] / NM, data[e, i, S_Y] / NM
        heading[e, i] = data[e, i, S_PSI]
        vel[e, i, 0], vel[e, i, 1] = ve / KN, vn / KN
        sog[e, i] = math.hypot(ve, vn) / KN


__all__ = [
    "MAX_SUBSTEP_S",
    "N_PARAMS",
    "ShipState",
    "advance",
    "ground_velocity",
    "sensed_motion",
    "step",
    "substeps",
    "velocity_over_ground",
    "vessel_params",
    "weather_array",
]
