"""Wind, waves and current (τ_w): conventions, switches, and closed-form checks."""

import math

import numpy as np
import pytest

from marine_marl.units import KN
from marine_marl.vessel import load_vessel_type
from marine_marl.vessel.disturbances import (
    W_CUR_E,
    W_CUR_N,
    W_WAVE_A,
    W_WAVE_E,
    W_WAVE_K,
    W_WAVE_N,
    W_WAVE_PHASE,
    W_WAVE_W,
    W_WIND_E,
    W_WIND_N,
    Current,
    Disturbances,
    G,
    Waves,
    Wind,
    weather_array,
)
from marine_marl.vessel.dynamics import ShipState, ground_velocity, step, vessel_params
from marine_marl.vessel.forces import wave_force, wind_force

VT = load_vessel_type("usv7m")
P = vessel_params(VT)


def track(weather, seconds=60.0, rudder=0.3, u0=10 * KN, psi=0.4):
    s = ShipState.create(1, 1, u=u0, psi=psi)
    out = []
    for k in range(int(seconds / 5)):
        step(s, P, rudder, u0, 5.0 * k, 5.0, weather)
        out.append(s.data.copy())
    return np.array(out)


def test_table2_values_become_the_weather_row():
    w = weather_array(Disturbances.table2(), n_envs=2, seed=0)[0]
    omega = 2 * math.pi / 8.0
    assert w[W_WAVE_A] == pytest.approx(0.18 / (2 * math.sqrt(2)))  # a² = Hs²/8: the sea's energy
    assert w[W_WAVE_W] == pytest.approx(omega)
    assert w[W_WAVE_K] == pytest.approx(omega**2 / G)
    toward = math.radians(35.0 + 180.0)  # wind and waves come FROM 35°
    assert (w[W_WAVE_E], w[W_WAVE_N]) == pytest.approx((math.sin(toward), math.cos(toward)))
    assert (w[W_WIND_E], w[W_WIND_N]) == pytest.approx((0.33 * math.sin(toward), 0.33 * math.cos(toward)))
    assert (w[W_CUR_E], w[W_CUR_N]) == (0.0, 0.0)  # Table 2 has no current


def test_disturbances_off_means_none_of_their_forces():
    off = Disturbances(
        wind=Wind(speed_ms=20.0),
        waves=Waves(significant_height_m=3.0),
        current=Current(speed_ms=2.0, direction_deg=90.0),
    )
    assert np.all(weather_array(off, 3, seed=1) == 0.0)
    assert np.array_equal(track(weather_array(off)), track(None))


def test_calm_air_adds_no_wind_force():
    """The calm-air drag is inside the fitted hull resistance: wind switched on at 0 m/s changes nothing."""
    calm = weather_array(Disturbances(wind=Wind(enabled=True, speed_ms=0.0)))
    assert np.array_equal(track(calm), track(None))


def test_uniform_current_drifts_a_stopped_vessel_at_the_current_velocity():
    w = weather_array(Disturbances(current=Current(enabled=True, speed_ms=0.7, direction_deg=60.0)))
    s = ShipState.create(1, 1, psi=1.0)
    for k in range(20):
        step(s, P, 0.0, 0.0, 5.0 * k, 5.0, w)
    toward = math.radians(60.0)  # the current's direction is where it flows TO
    assert (s.x[0, 0], s.y[0, 0]) == pytest.approx((70 * math.sin(toward), 70 * math.cos(toward)), abs=1e-9)
    assert np.all(s.data[0, 0, 3:] == 0.0)  # no speed through the water, no turn
    ve, vn = ground_velocity(s, w)
    assert (ve[0, 0], vn[0, 0]) == pytest.approx((0.7 * math.sin(toward), 0.7 * math.cos(toward)))


def test_current_only_carries_the_manoeuvre():
    """ν is relative to the water, so a uniform current adds V_c t to the still-water track and nothing else."""
    w = weather_array(Disturbances(current=Current(enabled=True, speed_ms=0.5, direction_deg=200.0)))
    still, moving = track(None), track(w)
    t = 5.0 * np.arange(1, len(still) + 1)
    np.testing.assert_allclose(moving[:, 0, 0, 0], still[:, 0, 0, 0] + w[0, W_CUR_E] * t, atol=1e-9)
    np.testing.assert_allclose(moving[:, 0, 0, 1], still[:, 0, 0, 1] + w[0, W_CUR_N] * t, atol=1e-9)
    np.testing.assert_allclose(moving[:, 0, 0, 2:], still[:, 0, 0, 2:], atol=1e-12)


def test_wind_force_signs():
    kx, ky, kn = 1.0, 2.0, 3.0
    # head wind of 5 m/s on a ship at rest: pushed astern
    assert wind_force(5.0, 0.0, 0.0, 0.0, kx, ky, kn) == pytest.approx((-25.0, 0.0, 0.0))
    # wind from starboard (the ship moves to starboard relative to the air): pushed to port
    assert wind_force(0.0, 5.0, 0.0, 0.0, kx, ky, kn) == pytest.approx((0.0, -50.0, 0.0))
    # from the starboard bow: the bow falls off to port, downwind
    assert wind_force(5.0, 5.0, 0.0, 0.0, kx, ky, kn)[2] < 0


def test_wind_drives_a_stopped_vessel_downwind():
    w = weather_array(Disturbances(wind=Wind(enabled=True, speed_ms=10.0, direction_deg=35.0)))
    s = ShipState.create(1, 1, psi=math.radians(125.0))  # beam on
    for k in range(12):
        step(s, P, 0.0, 0.0, 5.0 * k, 5.0, w)
    d = np.array([s.x[0, 0], s.y[0, 0]])
    downwind = np.array([math.sin(math.radians(215.0)), math.cos(math.radians(215.0))])
    assert d @ downwind > 0.9 * np.linalg.norm(d) > 0


def test_wave_force_first_order_averages_out_and_drift_follows_the_waves():
    theta = np.linspace(0, 2 * math.pi, 64, endpoint=False)
    cb, sb = math.cos(0.7), math.sin(0.7)
    x, y, n = (
        np.array(f)
        for f in zip(*(wave_force(t, cb, sb, 0.04, 0.06, 0.0, 852.0, 1434.0, 5027.0, 7.0, 3.66) for t in theta))
    )
    assert np.abs([x.mean(), y.mean(), n.mean()]).max() < 1e-9
    assert np.abs(y).max() > 0
    fx, fy, fn = wave_force(1.0, cb, sb, 0.0, 0.06, 2.0, 852.0, 1434.0, 5027.0, 7.0, 3.66)
    f = 2.0 * (7.0 * abs(sb) + 3.66 * abs(cb))
    assert (fx, fy, fn) == pytest.approx((f * cb, f * sb, 0.0))


def beam_on_in_waves(period_s, height_m, seconds, dt=0.25):
    w = weather_array(
        Disturbances(waves=Waves(enabled=True, significant_height_m=height_m, period_s=period_s, direction_deg=0.0)),
        seed=4,
    )
    s = ShipState.create(1, 1, psi=math.pi / 2)  # heading east, beam on to waves from the north
    v = []
    for k in range(int(seconds / dt)):
        step(s, P, 0.0, 0.0, dt * k, dt, w)
        v.append(s.v[0, 0])
    return s, np.array(v), w[0]


def test_small_hull_rides_the_long_wave():
    """λ = 100 m against L = 7 m: a stopped hull sways with the water's orbital velocity ω a e^(-kT/2)."""
    s, v, w = beam_on_in_waves(8.0, 1.0, 200.0)
    orbital = w[W_WAVE_W] * w[W_WAVE_A] * math.exp(-0.5 * w[W_WAVE_K] * VT.draft_m)
    amplitude = 0.5 * (v[400:].max() - v[400:].min())
    assert 0.8 * orbital < amplitude < 1.05 * orbital
    assert abs(s.y[0, 0]) < 1.0  # long waves pass a small hull: next to no drift


def test_short_waves_drift_the_hull_the_way_they_travel():
    s, _, _ = beam_on_in_waves(2.5, 0.5, 120.0)  # λ = 10 m: a good part reflected
    assert s.y[0, 0] < -1.0
    assert abs(s.x[0, 0]) < abs(s.y[0, 0])  # from the north: to the south


def test_wave_phase_comes_from_the_seed():
    d = Disturbances.table2()
    assert np.array_equal(weather_array(d, 4, seed=9), weather_array(d, 4, seed=9))
    phases = weather_array(d, 4, seed=9)[:, W_WAVE_PHASE]
    assert len(set(phases)) == 4
    assert not np.array_equal(phases, weather_array(d, 4, seed=10)[:, W_WAVE_PHASE])
