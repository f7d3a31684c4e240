"""Ship dynamics: closed-form and symmetry checks of the Fossen 3DOF model, its actuators and its integrator."""

import math

import numpy as np
import pytest

from marine_marl.units import KN, NM, wrap_pi
from marine_marl.vessel import load_vessel_type
from marine_marl.vessel.dynamics import (
    MAX_SUBSTEP_S,
    ShipState,
    ground_velocity,
    sensed_motion,
    step,
    substeps,
    vessel_params,
)

VT = load_vessel_type("usv7m")
P = vessel_params(VT)
U14 = 14 * KN


def variant(**groups):
    """usv7m with some fields of its sub-models replaced, e.g. variant(propulsion={"astern_fraction": 0.0})."""
    return VT.model_copy(update={g: getattr(VT, g).model_copy(update=v) for g, v in groups.items()})


def run(state, params, rudder, speed, seconds, dt=5.0, weather=None, max_substep=MAX_SUBSTEP_S, record=False):
    out, t = [], 0.0
    while t < seconds - 1e-9:
        step(state, params, rudder, speed, t, dt, weather, max_substep)
        t += dt
        if record:
            out.append(state.data.copy())
    return np.array(out) if record else state


def test_substeps_never_exceed_half_a_second():
    assert MAX_SUBSTEP_S <= 0.5
    assert substeps(5.0) == (20, 0.25)
    assert substeps(5.0, 0.5) == (10, 0.5)
    n, h = substeps(1.2, 0.5)
    assert n == 3
    assert h == pytest.approx(0.4)
    assert substeps(0.05, 0.05) == (1, 0.05)


@pytest.mark.parametrize("heading_deg", [0.0, 90.0, 180.0, 270.0, 35.0])
def test_frames_compass_heading_in_an_east_north_plane(heading_deg):
    """η̇ = R(ψ)ν with x east, y north, compass ψ: a ship steaming straight moves along (sin ψ, cos ψ)."""
    psi = math.radians(heading_deg)
    s = ShipState.create(1, 1, psi=psi, u=U14)
    run(s, P, 0.0, U14, 10.0)
    assert s.x[0, 0] == pytest.approx(10 * U14 * math.sin(psi), abs=1e-6)
    assert s.y[0, 0] == pytest.approx(10 * U14 * math.cos(psi), abs=1e-6)


def test_frames_starboard_is_clockwise():
    """Heading north, starboard is east: sway v > 0 moves the ship east; starboard rudder turns it clockwise."""
    s = ShipState.create(1, 1, v=1.0)
    step(s, P, 0.0, 0.0, 0.0, 0.5)
    assert s.x[0, 0] > 0
    assert abs(s.y[0, 0]) < 1e-3
    s = ShipState.create(1, 1, u=U14)
    step(s, P, math.radians(25), U14, 0.0, 5.0)
    assert s.psi[0, 0] > 0
    assert s.r[0, 0] > 0
    assert s.x[0, 0] > 0


def test_steady_speed_under_constant_thrust_solves_the_damping_law():
    """Thrust held at T (a static limit the loop saturates on): T = -X_u u - X_|u|u u², solved for u."""
    thrust = 800.0
    vt = VT.model_copy(
        update={"power_kw": 1e6, "propulsion": VT.propulsion.model_copy(update={"bollard_thrust_n": thrust})}
    )
    s = run(ShipState.create(1, 1), vessel_params(vt), 0.0, vt.max_speed_ms, 300.0)
    a, b = -VT.damping.X_u, -VT.damping.X_uu
    u = (-a + math.sqrt(a * a + 4 * b * thrust)) / (2 * b)
    assert s.u[0, 0] == pytest.approx(u, rel=1e-9)


def test_full_power_reaches_and_never_exceeds_the_maximum_speed():
    track = run(ShipState.create(1, 1), P, 0.0, 30 * KN, 120.0, record=True)  # command above 20 kn: clipped
    u = track[:, 0, 0, 3]
    assert u[-1] == pytest.approx(VT.max_speed_ms, abs=2e-3)
    assert np.all(u <= VT.max_speed_ms + 2e-3)


def test_speed_loop_holds_a_commanded_speed_without_steady_error():
    s = run(ShipState.create(1, 1), P, 0.0, U14, 200.0)
    assert s.u[0, 0] == pytest.approx(U14, abs=1e-6)
    s = run(ShipState.create(1, 1, u=U14), P, 0.0, U14, 20.0)  # created in equilibrium: stays there
    assert s.u[0, 0] == pytest.approx(U14, abs=1e-12)
    assert s.speed_int[0, 0] == pytest.approx(0.0, abs=1e-12)


def test_zero_thrust_speed_decays_monotonically_as_the_closed_form():
    """No thrust (no astern power, command 0): m11 u̇ = X_u u + X_|u|u u², a Bernoulli equation with the solution
    1/u(t) = (1/u0 + b/a) exp(-a t / m11) - b/a."""
    vt = variant(propulsion={"astern_fraction": 0.0})
    track = run(ShipState.create(1, 1, u=VT.max_speed_ms), vessel_params(vt), 0.0, 0.0, 100.0, dt=0.5, record=True)
    u = track[:, 0, 0, 3]
    assert np.all(np.diff(u) < 0)
    assert np.all(u > 0)
    a, b = VT.damping.X_u, VT.damping.X_uu
    m11 = VT.mass_kg - VT.added_mass.X_udot
    t = 0.5 * np.arange(1, len(u) + 1)
    closed = 1 / ((1 / VT.max_speed_ms + b / a) * np.exp(-a * t / m11) - b / a)
    np.testing.assert_allclose(u, closed, rtol=1e-6)


def test_zero_speed_has_no_singularity():
    s = run(ShipState.create(1, 1), P, math.radians(25), 0.0, 30.0)  # at rest, full rudder, no speed command
    assert np.all(s.data[..., :7] == 0.0)
    assert s.delta[0, 0] == pytest.approx(math.radians(25))
    s = run(ShipState.create(1, 1), P, math.radians(25), 20 * KN, 30.0)  # from rest: the slipstream steers
    assert np.all(np.isfinite(s.data))
    assert s.r[0, 0] > 0


def test_zero_rudder_in_still_water_keeps_the_heading():
    psi = math.radians(37.0)
    s = run(ShipState.create(1, 1, psi=psi, u=U14), P, 0.0, 20 * KN, 200.0)
    assert s.psi[0, 0] == psi
    assert s.v[0, 0] == 0.0
    assert s.r[0, 0] == 0.0
    assert math.atan2(s.x[0, 0], s.y[0, 0]) == pytest.approx(psi, abs=1e-12)


@pytest.mark.parametrize("speed_kn", [3.0, 14.0, 20.0])
def test_straight_line_stable(speed_kn):
    """A yaw disturbance dies out with the rudder amidships: the hull is directionally stable at 3 to 20 kn."""
    u0 = speed_kn * KN
    s = run(ShipState.create(1, 1, u=u0, r=0.1), P, 0.0, u0, 60.0)
    assert abs(s.r[0, 0]) < 1e-4
    assert abs(s.v[0, 0]) < 1e-4


@pytest.mark.parametrize("speed_kn", [3.0, 14.0, 20.0])
def test_port_and_starboard_turns_mirror_each_other(speed_kn):
    u0 = speed_kn * KN
    stbd = run(ShipState.create(1, 1, u=u0), P, math.radians(25), u0, 60.0, record=True)
    port = run(ShipState.create(1, 1, u=u0), P, math.radians(-25), u0, 60.0, record=True)
    mirror = np.array([-1, 1, -1, 1, -1, -1, 1, -1])  # x, y, ψ, u, v, r, speed_int, δ
    np.testing.assert_allclose(port, stbd * mirror, rtol=0, atol=1e-9)


def test_heading_wraps_to_minus_pi_pi():
    s = ShipState.create(1, 1, psi=math.radians(350.0), u=U14)
    assert s.psi[0, 0] == pytest.approx(math.radians(-10.0))
    track = run(s, P, math.radians(25), U14, 120.0, dt=1.0, record=True)
    psi = track[:, 0, 0, 2]
    assert np.all((psi >= -math.pi) & (psi < math.pi))
    turn = np.diff(np.unwrap(psi))
    assert np.all(turn > 0)
    assert np.unwrap(psi)[-1] - psi[0] > 4 * math.pi  # turned, continuously, past 720°


def test_rudder_servo_is_rate_limited_and_clipped():
    s = ShipState.create(1, 1, u=U14)
    rate = math.radians(VT.rudder.rate_deg_s)
    step(s, P, math.radians(40), U14, 0.0, 0.5)  # command beyond the 25° maximum
    assert s.delta[0, 0] == pytest.approx(0.5 * rate)
    step(s, P, math.radians(40), U14, 0.5, 5.0)
    assert s.delta[0, 0] == pytest.approx(math.radians(VT.max_rudder_deg))


def random_batch(seed, n_envs=3, n_ships=4):
    rng = np.random.default_rng(seed)
    other = variant(rudder={"area_m2": 0.12}, damping={"N_ur": -1500.0})
    types = [[VT if rng.random() < 0.5 else other for _ in range(n_ships)] for _ in range(n_envs)]
    shape = (n_envs, n_ships)
    s = ShipState.create(
        n_envs,
        n_ships,
        x=rng.uniform(-500, 500, shape),
        y=rng.uniform(-500, 500, shape),
        psi=rng.uniform(-math.pi, math.pi, shape),
        u=rng.uniform(0, 10, shape),
        v=rng.uniform(-1, 1, shape),
        r=rng.uniform(-0.3, 0.3, shape),
    )
    rudder = rng.uniform(-0.5, 0.5, shape)
    speed = rng.uniform(0, 11, shape)
    return s, vessel_params(types, n_envs), rudder, speed


def weather(n_envs, seed=3):
    from marine_marl.vessel.disturbances import Current, Disturbances, Wind, weather_array

    d = Disturbances.table2().model_copy(
        update={
            "current": Current(enabled=True, speed_ms=0.6, direction_deg=120.0),
            "wind": Wind(enabled=True, speed_ms=8.0, direction_deg=35.0),
        }
    )
    return weather_array(d, n_envs, seed)


def test_batched_step_equals_one_ship_step_ship_by_ship():
    s, params, rudder, speed = random_batch(1)
    w = weather(3)
    batch = s.copy()
    for k in range(4):
        step(batch, params, rudder, speed, 5.0 * k, 5.0, w)
    for e in range(3):
        for i in range(4):
            one = ShipState(s.data[e : e + 1, i : i + 1].copy())
            for k in range(4):
                step(one, params[e : e + 1, i : i + 1].copy(), rudder[e, i], speed[e, i], 5.0 * k, 5.0, w[e : e + 1])
            np.testing.assert_allclose(one.data[0, 0], batch.data[e, i], rtol=0, atol=1e-12)


@pytest.mark.parametrize("parallel", [False, True])
def test_ships_not_moving_keep_their_state_and_the_others_move_as_without_them(parallel):
    s, params, rudder, speed = random_batch(2)
    w = weather(3)
    moving = np.random.default_rng(5).random(s.shape) < 0.5
    every, some = s.copy(), s.copy()
    step(every, params, rudder, speed, 0.0, 5.0, w, parallel=parallel)
    step(some, params, rudder, speed, 0.0, 5.0, w, parallel=parallel, moving=moving)
    assert np.array_equal(some.data[~moving], s.data[~moving])
    assert np.array_equal(some.data[moving], every.data[moving])
    assert not np.array_equal(every.data[~moving], s.data[~moving])


def test_same_inputs_give_bit_identical_outputs():
    outs = []
    for _ in range(2):
        s, params, rudder, speed = random_batch(7)
        run(s, params, rudder, speed, 50.0, weather=weather(3, seed=11))
        outs.append(s.data)
    assert np.array_equal(outs[0], outs[1])


def test_ground_velocity_adds_the_current():
    s = ShipState.create(1, 2, psi=[0.0, math.pi / 2], u=[2.0, 3.0])
    w = weather(1)
    ve, vn = ground_velocity(s, w)
    np.testing.assert_allclose(ve[0], [w[0, 10], 3.0 + w[0, 10]], atol=1e-12)
    np.testing.assert_allclose(vn[0], [2.0 + w[0, 11], w[0, 11]], atol=1e-12)


def test_sensed_motion_reads_the_state_in_nm_and_kn():
    s = ShipState.create(1, 2, x=[1852.0, -926.0], y=[3704.0, 0.0], psi=[0.0, math.pi / 2], u=[2.0, 3.0], v=[0.5, 0.0])
    w = weather(1)
    pos, heading, vel, sog = sensed_motion(s, w)
    np.testing.assert_array_equal(pos[0], [[1.0, 2.0], [-0.5, 0.0]])
    np.testing.assert_array_equal(heading, s.psi)
    ve, vn = ground_velocity(s, w)
    np.testing.assert_allclose(vel[..., 0], ve / KN, rtol=1e-15)
    np.testing.assert_allclose(vel[..., 1], vn / KN, rtol=1e-15)
    np.testing.assert_allclose(sog, np.hypot(ve, vn) / KN, rtol=1e-15)
    assert pos[0, 0, 0] * NM == s.x[0, 0]


def test_rk4_substeps_converge():
    """The default substep against 0.05 s through a hard 20°/20° zig-zag at 20 kn: the scheme, not the step, sets
    the result (docs/model.md quotes the figures)."""

    def zigzag(h):
        s = ShipState.create(1, 1, u=VT.max_speed_ms)
        out = []
        for k in range(12):
            step(s, P, math.radians(20) * (1 if k // 2 % 2 == 0 else -1), VT.max_speed_ms, 5.0 * k, 5.0, max_substep=h)
            out.append(s.data[0, 0].copy())
        return np.array(out)

    coarse, fine = zigzag(MAX_SUBSTEP_S), zigzag(0.05)
    assert np.max(np.hypot(*(coarse - fine)[:, :2].T)) < 0.1  # m, over 60 s and 600 m run
    assert np.max(np.abs(wrap_pi(coarse - fine)[:, 2])) < math.radians(0.05)


def test_stays_bounded_over_the_operating_envelope():
    """Random hard-over and speed commands, 64 ships for 500 s: the default substep keeps RK4 stable."""
    rng = np.random.default_rng(5)
    s = ShipState.create(1, 64, u=rng.uniform(0, VT.max_speed_ms, 64))
    params = vessel_params([VT] * 64)
    for k in range(100):
        rudder = rng.choice([-1.0, 0.0, 1.0], (1, 64)) * math.radians(25)
        speed = rng.uniform(0, VT.max_speed_ms, (1, 64)) * (rng.random((1, 64)) > 0.2)
        step(s, params, rudder, speed, 5.0 * k, 5.0)
        assert np.all(np.isfinite(s.data))
        assert np.all(np.abs(s.u) <= VT.max_speed_ms + 1e-3)
        assert np.all(np.abs(s.r) < 1.0)
