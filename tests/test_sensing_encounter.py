"""Encounters: CPA/TCPA in closed form, COLREGs sectors on both sides of each boundary, Table 3, the held encounter
and the per-step judgement."""

import numpy as np
import pytest

from marine_marl.sensing.action_area import ActionAreaConfig
from marine_marl.sensing.encounter import (
    Compliance,
    Encounter,
    EncounterConfig,
    EncounterState,
    assess_encounters,
)
from marine_marl.sensing.radar import RadarConfig
from marine_marl.sensing.ship_domain import DomainConfig, domain_radii

BEARINGS = RadarConfig().bearings()
CFG = EncounterConfig()
AREA = ActionAreaConfig()
EPS = 0.05  # deg, either side of a boundary


def fleet(*ships):
    """(x nm, y nm, heading deg, speed kn) per ship -> pos, vel, heading (one env)."""
    s = np.array(ships, float)
    heading = np.deg2rad(s[:, 2])
    vel = s[:, 3, None] * np.column_stack([np.sin(heading), np.cos(heading)])
    return s[None, :, :2], vel[None], heading[None]


def assess(*ships, state=None, active=None, cfg=CFG):
    pos, vel, heading = fleet(*ships)
    n = pos.shape[1]
    state = EncounterState.zeros(1, n) if state is None else state
    act = np.ones((1, n), bool) if active is None else np.array([active])
    radii = domain_radii(np.linalg.norm(vel, axis=-1), 7.0, BEARINGS, DomainConfig())
    return assess_encounters(pos, vel, heading, act, radii, state, cfg, AREA), state


def at_bearing(rng_nm, bearing_deg, heading_deg=0.0):
    b = np.deg2rad(bearing_deg + heading_deg)
    return rng_nm * np.sin(b), rng_nm * np.cos(b)


# --- CPA and TCPA -----------------------------------------------------------------------------------------------


def test_cpa_of_an_offset_head_on_pass():
    rep, _ = assess((0, 0, 0, 10), (0.5, 5, 180, 10))
    assert rep.tcpa_s[0, 0, 1] == pytest.approx(900.0)  # 5 nm at 20 kn closing
    assert rep.dcpa_nm[0, 0, 1] == pytest.approx(0.5)
    assert rep.range_nm[0, 0, 1] == pytest.approx(np.hypot(0.5, 5))
    assert rep.rel_bearing[0, 0, 1] == pytest.approx(np.arctan2(0.5, 5))
    assert rep.course_diff[0, 0, 1] == pytest.approx(-np.pi)


def test_cpa_without_relative_motion_and_when_opening():
    rep, _ = assess((0, 0, 30, 10), (1, 1, 30, 10))
    assert rep.tcpa_s[0, 0, 1] == 0.0
    assert rep.dcpa_nm[0, 0, 1] == pytest.approx(np.sqrt(2))
    assert rep.situation[0, 0, 1] == Encounter.NONE
    rep, _ = assess((0, 0, 0, 10), (0, -1, 180, 5))  # astern and going away
    assert rep.tcpa_s[0, 0, 1] < 0
    assert rep.situation[0, 0, 1] == Encounter.NONE


def test_cpa_equals_sampled_minimum():
    rng = np.random.default_rng(2)
    for _ in range(50):
        a, b = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
        ha, hb, va, vb = rng.uniform(0, 360), rng.uniform(0, 360), rng.uniform(0, 20), rng.uniform(0, 20)
        rep, _ = assess((*a, ha, va), (*b, hb, vb))
        pos, vel, _ = fleet((*a, ha, va), (*b, hb, vb))
        t = np.linspace(-2, 2, 400001)  # hours
        rel = (pos[0, 1] - pos[0, 0]) + np.outer(t, vel[0, 1] - vel[0, 0])
        d = np.linalg.norm(rel, axis=1)
        assert rep.dcpa_nm[0, 0, 1] == pytest.approx(d.min(), abs=1e-6)
        assert rep.tcpa_s[0, 0, 1] == pytest.approx(t[d.argmin()] * 3600, abs=0.05)


# --- sectors -------------------------------------------------------------------------------------------------------


def situation(ts_bearing, ts_heading, os_speed=10.0, ts_speed=10.0, rng_nm=2.0):
    rep, _ = assess((0, 0, 0, os_speed), (*at_bearing(rng_nm, ts_bearing), ts_heading, ts_speed))
    return Encounter(rep.situation[0, 0, 1]), Encounter(rep.situation[0, 1, 0])


@pytest.mark.parametrize(
    "bearing, want",
    [
        (6 - EPS, Encounter.HEAD_ON),
        (6 + EPS, Encounter.CROSSING_GIVE_WAY),
        (-6 + EPS, Encounter.HEAD_ON),
        (-6 - EPS, Encounter.CROSSING_STAND_ON),
    ],
)
def test_head_on_sector_of_the_ts_bearing(bearing, want):
    # The TS heads straight at the OS, so she sees the OS dead ahead.
    assert situation(bearing, bearing + 180)[0] == want


@pytest.mark.parametrize(
    "ts_heading, want",
    [
        (180 + 6 - EPS, Encounter.HEAD_ON),
        (180 + 6 + EPS, Encounter.CROSSING_GIVE_WAY),
        (180 - 6 - EPS, Encounter.CROSSING_GIVE_WAY),
    ],
)
def test_head_on_needs_the_os_ahead_of_the_ts_too(ts_heading, want):
    # The TS dead ahead; her heading decides whether she sees the OS within ±6° of her bow.
    assert situation(0.0, ts_heading)[0] == want


@pytest.mark.parametrize(
    "ts_heading, want", [(67.5 - EPS, Encounter.OVERTAKING), (67.5 + EPS, Encounter.CROSSING_GIVE_WAY)]
)
def test_overtaking_is_more_than_22_5_deg_abaft_the_ts_beam(ts_heading, want):
    # The TS 1 nm dead ahead at 5 kn; the OS, at 14 kn, bears 180° − heading from her bow.
    own, theirs = situation(0.0, ts_heading, os_speed=14.0, ts_speed=5.0, rng_nm=1.0)
    assert own == want
    # The TS has the OS on her starboard quarter: abaft the limit she is overtaken, forward of it she gives way.
    assert theirs == (Encounter.BEING_OVERTAKEN if want == Encounter.OVERTAKING else Encounter.CROSSING_GIVE_WAY)


@pytest.mark.parametrize(
    "bearing, want",
    [
        (112.5 + EPS, Encounter.BEING_OVERTAKEN),
        (112.5 - EPS, Encounter.CROSSING_GIVE_WAY),
        (-112.5 - EPS, Encounter.BEING_OVERTAKEN),
        (-112.5 + EPS, Encounter.CROSSING_STAND_ON),
    ],
)
def test_being_overtaken_from_abaft_the_beam(bearing, want):
    # The TS coming up at 20 kn on the OS's heading, the OS at 3 kn.
    assert situation(bearing, 0.0, os_speed=3.0, ts_speed=20.0, rng_nm=1.0)[0] == want


@pytest.mark.parametrize(
    "bearing, want",
    [(EPS, Encounter.CROSSING_GIVE_WAY), (0.0, Encounter.CROSSING_GIVE_WAY), (-EPS, Encounter.CROSSING_STAND_ON)],
)
def test_starboard_and_port_either_side_of_the_bow(bearing, want):
    assert situation(bearing, 270.0)[0] == want


TABLE3 = {  # OS start, OS goal, TS start, TS heading, TS speed; the OS's and the TS's situation
    "head-on": ((0, -2), (0.16, 3.83), (0, 3), 180.0, 7.71, Encounter.HEAD_ON, Encounter.HEAD_ON),
    "crossing give-way": (
        (0, -4.5),
        (0.16, 3.78),
        (1.7, 0),
        270.0,
        7.88,
        Encounter.CROSSING_GIVE_WAY,
        Encounter.CROSSING_STAND_ON,
    ),
    "overtaking": ((0, -4.5), (0.25, 2), (0, -3), 0.0, 4.74, Encounter.OVERTAKING, Encounter.BEING_OVERTAKEN),
    "crossing stand-on": (
        (0, -5),
        (-0.25, 1.04),
        (-2, 0),
        90.0,
        9.12,
        Encounter.CROSSING_STAND_ON,
        Encounter.CROSSING_GIVE_WAY,
    ),
}


@pytest.mark.parametrize("case", list(TABLE3))
def test_table3_encounters(case):
    os0, goal, ts0, ts_heading, ts_speed, want_os, want_ts = TABLE3[case]
    os_heading = np.rad2deg(np.arctan2(goal[0] - os0[0], goal[1] - os0[1]))
    ships = [(*os0, os_heading, 14.0), (*ts0, ts_heading, ts_speed)]
    state = EncounterState.zeros(1, 2)
    rep, _ = assess(*ships, state=state)
    assert (rep.situation[0, 0, 1], rep.situation[0, 1, 0]) == (want_os, want_ts)
    # Run both ships on until the TS is in the OS's action area: the encounter is held with that class.
    pos, vel, _ = fleet(*ships)
    for t in np.arange(0, 1200, 5.0) / 3600:
        p = pos[0] + vel[0] * t
        rep, _ = assess((*p[0], os_heading, 14.0), (*p[1], ts_heading, ts_speed), state=state)
        if rep.in_action_area[0, 0, 1]:
            break
    assert state.encounter[0, 0, 1] == want_os
    stand_on = want_os == Encounter.CROSSING_STAND_ON
    # Holding course and speed, not turning: the stand-on OS complies, the give-way one does not.
    assert rep.compliance[0, 0, 1] == (Compliance.COMPLIANT if stand_on else Compliance.VIOLATION)


# --- the held encounter and the judgement -----------------------------------------------------------------------


def test_head_on_alteration_keeps_the_encounter_and_complies():
    state = EncounterState.zeros(1, 2)
    ts = (0.0, 2.0, 180.0, 10.0)
    rep, _ = assess((0, 0, 0, 14), ts, state=state)
    assert rep.in_action_area[0, 0, 1]
    assert state.encounter[0, 0, 1] == Encounter.HEAD_ON
    assert rep.compliance[0, 0, 1] == Compliance.VIOLATION  # standing on into a head-on
    rep, _ = assess((0, 0, 20, 14), ts, state=state)
    assert rep.compliance[0, 0, 1] == Compliance.VIOLATION  # 20° to starboard is not yet readily apparent
    rep, _ = assess((0, 0, -35, 14), ts, state=state)
    assert rep.compliance[0, 0, 1] == Compliance.VIOLATION  # to port
    rep, _ = assess((0.05, 0.1, 35, 14), ts, state=state)
    assert rep.situation[0, 0, 1] != Encounter.HEAD_ON  # read afresh it would be another situation,
    assert state.encounter[0, 0, 1] == Encounter.HEAD_ON  # but the encounter holds,
    assert rep.dcpa_nm[0, 0, 1] < CFG.safe_cpa_nm
    assert rep.compliance[0, 0, 1] == Compliance.COMPLIANT  # and 35° to starboard is a readily apparent alteration
    rep, _ = assess((0, 0, 0, 14), (0.0, 4.0, 180.0, 10.0), state=state)  # the TS outside the action area
    assert state.encounter[0, 0, 1] == Encounter.NONE
    assert rep.compliance[0, 0, 1] == Compliance.NOT_APPLICABLE


@pytest.mark.parametrize(
    "classify_at, want", [("action_area", Encounter.CROSSING_GIVE_WAY), ("risk", Encounter.HEAD_ON)]
)
def test_with_classify_at_risk_the_type_is_the_onset_geometry_not_the_approach(classify_at, want):
    # a TS 7 nm dead ahead on the reciprocal course, risk 17.5 min out: head-on. The observer then yaws 12° to port
    # and enters the TS's action area with it 23° on her starboard bow.
    cfg = EncounterConfig(classify_at=classify_at)
    state = EncounterState.zeros(1, 2)
    rep, _ = assess((0, 0, 0, 14), (0.0, 7.0, 180.0, 10.0), state=state, cfg=cfg)
    assert not rep.in_action_area[0, 0, 1]
    assert state.onset[0, 0, 1] == (Encounter.HEAD_ON if classify_at == "risk" else Encounter.NONE)
    rep, _ = assess((-0.3, 4.0, -12, 14), (0.0, 5.5, 180.0, 10.0), state=state, cfg=cfg)
    assert rep.in_action_area[0, 0, 1]
    assert rep.situation[0, 0, 1] == Encounter.CROSSING_GIVE_WAY  # the geometry at the entry, read afresh
    assert state.encounter[0, 0, 1] == want
    # past and clear: the onset is forgotten
    assess((0, 0, 0, 14), (0.5, -2.5, 180.0, 10.0), state=state, cfg=cfg)
    assert state.onset[0, 0, 1] == Encounter.NONE


def test_give_way_must_not_pass_ahead():
    state = EncounterState.zeros(1, 2)
    ts = (1.0, 0.7, 270.0, 5.0)
    assess((0, 0, 0, 14), ts, state=state)
    assert state.encounter[0, 0, 1] == Encounter.CROSSING_GIVE_WAY
    # 40° to starboard at 14 kn takes the OS across the slow TS's bow.
    rep, _ = assess((0, 0, 40, 14), ts, state=state)
    cpa = np.array(ts[:2]) + (rep.tcpa_s[0, 0, 1] / 3600) * (
        np.array([-5.0, 0]) - 14 * np.array([np.sin(np.deg2rad(40)), np.cos(np.deg2rad(40))])
    )
    assert -cpa[0] < 0  # the OS (at -cpa from the TS) is west of her, ahead of a TS heading west
    assert rep.dcpa_nm[0, 0, 1] < CFG.safe_cpa_nm
    assert rep.compliance[0, 0, 1] == Compliance.VIOLATION
    rep, _ = assess((0, 0, 0, 3), ts, state=state)  # slowed to a fifth: the TS crosses ahead
    assert rep.compliance[0, 0, 1] == Compliance.COMPLIANT


def test_stand_on_holds_course_and_speed_until_immediate_danger():
    state = EncounterState.zeros(1, 2)
    ts = (-1.0, 0.9, 90.0, 8.0)  # from port
    rep, _ = assess((0, 0, 0, 14), ts, state=state)
    assert state.encounter[0, 0, 1] == Encounter.CROSSING_STAND_ON
    assert rep.compliance[0, 0, 1] == Compliance.COMPLIANT
    for own in ((0, 0, 4, 14.5), (0, 0, 0, 13.2)):
        rep, _ = assess(own, ts, state=state)
        assert rep.compliance[0, 0, 1] == Compliance.COMPLIANT
    for own in ((0, 0, 10, 14), (0, 0, -10, 14), (0, 0, 0, 11)):
        rep, _ = assess(own, ts, state=state)
        assert rep.compliance[0, 0, 1] == Compliance.VIOLATION
    rep, _ = assess((0, 0, 30, 14), (-0.1, 0.1, 90.0, 8.0), state=state)  # inside the domain
    assert rep.immediate_danger[0, 0, 1]
    assert rep.in_danger[0, 0]
    assert rep.compliance[0, 0, 1] == Compliance.IMMEDIATE_DANGER


def test_a_stand_on_ship_left_late_is_free_to_act_but_not_to_port():
    ts_far, ts_near = (-1.0, 0.9, 90.0, 8.0), (-0.5, 0.45, 90.0, 8.0)  # from port; near: under 3 min to the CPA
    late = EncounterConfig(stand_on_late_tcpa_s=180.0)
    for cfg in (CFG, late):
        for course, want_late in ((30, Compliance.COMPLIANT), (-30, Compliance.VIOLATION)):
            state = EncounterState.zeros(1, 2)
            assess((0, 0, 0, 14), ts_far, state=state, cfg=cfg)
            assert state.encounter[0, 0, 1] == Encounter.CROSSING_STAND_ON
            rep, _ = assess((0, 0, course, 14), ts_near, state=state, cfg=cfg)
            assert 0 < rep.tcpa_s[0, 0, 1] <= 180.0 and rep.dcpa_nm[0, 0, 1] < CFG.safe_cpa_nm
            assert not rep.immediate_danger[0, 0, 1]
            want = want_late if cfg is late else Compliance.VIOLATION
            assert rep.compliance[0, 0, 1] == want, (course, cfg.stand_on_late_tcpa_s)
    state = EncounterState.zeros(1, 2)
    assess((0, 0, 0, 14), ts_far, state=state, cfg=late)
    rep, _ = assess((0, 0, 30, 14), ts_far, state=state, cfg=late)  # with time left she must still stand on
    assert rep.tcpa_s[0, 0, 1] > 180.0 and rep.compliance[0, 0, 1] == Compliance.VIOLATION


def test_overtaking_either_side():
    state = EncounterState.zeros(1, 2)
    ts = (0.0, 1.0, 0.0, 5.0)
    rep, _ = assess((0, 0, 0, 14), ts, state=state)
    assert state.encounter[0, 0, 1] == Encounter.OVERTAKING
    assert rep.compliance[0, 0, 1] == Compliance.VIOLATION
    for course, want in ((20, Compliance.VIOLATION), (35, Compliance.COMPLIANT), (-35, Compliance.COMPLIANT)):
        rep, _ = assess((0, 0, course, 14), ts, state=state)
        assert rep.compliance[0, 0, 1] == want
    rep, _ = assess((0, 0, 0, 6), ts, state=state)  # or slowed to less than half
    assert rep.compliance[0, 0, 1] == Compliance.COMPLIANT


def test_no_risk_of_collision_no_duty():
    rep, _ = assess((0, 0, 0, 14), (1.2, 2.0, 180.0, 10.0))  # nearly reciprocal but passing 1.2 nm off
    assert rep.in_action_area[0, 0, 1]
    assert rep.dcpa_nm[0, 0, 1] >= CFG.safe_cpa_nm
    assert rep.compliance[0, 0, 1] == Compliance.COMPLIANT


@pytest.mark.parametrize(
    "ts, start, departed, why",
    [
        ((0.0, 2.0, 180.0, 10.0), (0, 0, 0, 14), (0, 0, -60, 14), "head-on, a turn to port"),
        ((-1.0, 0.9, 90.0, 8.0), (0, 0, 0, 14), (0, 0, 45, 14), "stand-on, a turn away"),
    ],
)
def test_a_departure_that_opens_the_cpa_buys_no_freedom_with_the_held_motion(ts, start, departed, why):
    held = EncounterConfig(risk_motion="held")
    for cfg, want in ((CFG, Compliance.COMPLIANT), (held, Compliance.VIOLATION)):
        state = EncounterState.zeros(1, 2)
        assess(start, ts, state=state, cfg=cfg)
        assert state.encounter[0, 0, 1] != Encounter.NONE
        rep, _ = assess(departed, ts, state=state, cfg=cfg)
        assert state.encounter[0, 0, 1] != Encounter.NONE  # still closing: the encounter holds
        assert rep.dcpa_nm[0, 0, 1] >= CFG.safe_cpa_nm, why  # the departure itself opened the CPA
        assert rep.compliance[0, 0, 1] == want, (why, cfg.risk_motion)


def test_with_the_held_motion_turning_until_the_pair_opens_does_not_end_the_encounter():
    ts = (-1.0, 0.9, 90.0, 8.0)  # from port: the observer stands on
    for cfg, want_enc, want in (
        (CFG, Encounter.NONE, Compliance.COMPLIANT),
        (EncounterConfig(risk_motion="held"), Encounter.CROSSING_STAND_ON, Compliance.VIOLATION),
    ):
        state = EncounterState.zeros(1, 2)
        assess((0, 0, 0, 14), ts, state=state, cfg=cfg)
        rep, _ = assess((0, 0, 90, 14), ts, state=state, cfg=cfg)  # turned away onto the TS's course, outrunning her
        assert rep.tcpa_s[0, 0, 1] < 0.0  # the pair opens
        assert state.encounter[0, 0, 1] == want_enc, cfg.risk_motion
        assert rep.compliance[0, 0, 1] == want, cfg.risk_motion


def test_with_the_held_motion_a_position_clear_of_the_ts_frees_the_observer():
    held = EncounterConfig(risk_motion="held")
    state = EncounterState.zeros(1, 2)
    ts = (0.0, 2.0, 180.0, 10.0)
    assess((0, 0, 0, 14), ts, state=state, cfg=held)
    rep, _ = assess((0.3, 0.5, 0, 14), ts, state=state, cfg=held)  # back on her course, 0.3 nm to starboard
    assert rep.compliance[0, 0, 1] == Compliance.VIOLATION
    rep, _ = assess((1.2, 0.5, 0, 14), ts, state=state, cfg=held)  # back on her course, 1.2 nm to starboard
    assert rep.in_action_area[0, 0, 1] and state.encounter[0, 0, 1] == Encounter.HEAD_ON
    assert rep.compliance[0, 0, 1] == Compliance.COMPLIANT


def test_multi_ship_and_inactive_ships():
    ships = [(0, 0, 0, 14), (0, 2, 180, 10), (1.0, 1.0, 270, 8), (0, 10, 180, 10)]
    rep, _ = assess(*ships)
    assert rep.n_in_action_area[0, 0] == 2
    assert rep.multi_ship[0, 0]
    assert not rep.in_action_area[0, 0, 3]
    assert rep.compliance[0, 0, 3] == Compliance.NOT_APPLICABLE
    rep, state = assess(*ships, active=[True, True, False, True])
    assert rep.n_in_action_area[0, 0] == 1
    assert not rep.multi_ship[0, 0]
    assert (rep.compliance[0, 2] == 0).all()
    assert (rep.compliance[0, :, 2] == 0).all()
    assert (state.encounter[0, 2] == 0).all()


def test_state_reset():
    state = EncounterState.zeros(2, 2)
    state.encounter[:] = Encounter.HEAD_ON
    state.reset(np.array([True, False]))
    assert (state.encounter[0] == 0).all()
    assert (state.encounter[1] == Encounter.HEAD_ON).all()


@pytest.mark.parametrize("parallel", [False, True])
def test_batched_equals_one_env_at_a_time(parallel):
    rng = np.random.default_rng(7)
    B, N = 6, 5
    pos = rng.uniform(-2, 2, (B, N, 2))
    heading = rng.uniform(0, 2 * np.pi, (B, N))
    speed = rng.uniform(0, 20, (B, N))
    vel = speed[..., None] * np.stack([np.sin(heading), np.cos(heading)], axis=-1)
    active = rng.random((B, N)) > 0.15
    radii = domain_radii(speed, 7.0, BEARINGS, DomainConfig())
    states = [EncounterState.zeros(B, N)] + [EncounterState.zeros(1, N) for _ in range(B)]
    for _ in range(3):
        full = assess_encounters(pos, vel, heading, active, radii, states[0], CFG, AREA, parallel=parallel)
        for b in range(B):
            s = slice(b, b + 1)
            one = assess_encounters(pos[s], vel[s], heading[s], active[s], radii[s], states[b + 1], CFG, AREA)
            for name in (
                "range_nm",
                "dcpa_nm",
                "tcpa_s",
                "situation",
                "compliance",
                "in_action_area",
                "n_in_action_area",
                "multi_ship",
                "in_danger",
            ):
                np.testing.assert_array_equal(getattr(full, name)[b], getattr(one, name)[0])
            np.testing.assert_array_equal(states[0].encounter[b], states[b + 1].encounter[0])
        pos = pos + vel * (5 / 3600)
        heading = heading + rng.normal(0, 0.1, (B, N))  # turning: the judgement changes between steps
