"""The action area (Eq. 2) and what D_f = 1 nm with V_relative in m/s predicts for Table 3, against §4.3.1."""

import numpy as np
import pytest

from marine_marl.sensing.action_area import ActionAreaConfig, action_area_radius
from marine_marl.units import KN

# Table 3 with the OS at 14 kn toward her goal and each TS on a constant course (heading deg, speed kn).
TABLE3 = {  # OS start, OS goal, TS start, TS heading, TS speed, paper's entry (distance nm, time s)
    "head-on": ((0, -2), (0.16, 3.83), (0, 3), 180.0, 7.71, (2.94, 345)),
    "crossing give-way": ((0, -4.5), (0.16, 3.78), (1.7, 0), 270.0, 7.88, (3.2, 300)),
    "overtaking": ((0, -4.5), (0.25, 2), (0, -3), 0.0, 4.74, (1.5, 0)),
    "crossing stand-on": ((0, -5), (-0.25, 1.04), (-2, 0), 90.0, 9.12, (None, 655)),  # 655 s: the OS's first action
}
# What this model predicts, checked below and tabled in docs/model.md: (r_a nm, entry time s, distance nm).
PREDICTED = {
    "head-on": (2.865, 355, 2.860),
    "crossing give-way": (2.392, 555, 2.384),
    "overtaking": (1.796, 0, 1.500),
    "crossing stand-on": (2.462, 660, 2.446),
}
DT_S = 5.0  # the decision interval (docs/model.md, "Frames, units and time")


def entry(case, cfg):
    """(r_a, first step time at which the TS is inside the OS's action area, range then)."""
    os0, goal, ts0, ts_heading, ts_speed, _ = TABLE3[case]
    os0, goal, ts0 = (np.array(p, float) for p in (os0, goal, ts0))
    v_os = 14.0 * (goal - os0) / np.linalg.norm(goal - os0)
    v_ts = ts_speed * np.array([np.sin(np.deg2rad(ts_heading)), np.cos(np.deg2rad(ts_heading))])
    t = np.arange(0.0, 3600.0, DT_S)
    d = np.linalg.norm(ts0 - os0 + np.outer(t / 3600.0, v_ts - v_os), axis=1)
    r_a = float(action_area_radius(np.linalg.norm(v_ts - v_os), cfg))
    k = int(np.argmax(d < r_a))
    return r_a, t[k], d[k]


def test_eq2_units():
    cfg = ActionAreaConfig()
    assert action_area_radius(10.0 / KN, cfg) == pytest.approx(1.0 + 1.67)  # 10 m/s of closing speed
    assert action_area_radius(0.0, cfg) == cfg.d_f_nm
    knots = ActionAreaConfig(speed_unit="kn", d_f_nm=0.5)
    assert action_area_radius(6.0, knots) == pytest.approx(0.5 + 6 * 0.167)  # 10 minutes of closing


@pytest.mark.parametrize("case", list(TABLE3))
def test_predicted_entries(case):
    r_a, t, d = entry(case, ActionAreaConfig())
    assert (r_a, t, d) == pytest.approx(PREDICTED[case], abs=1e-3)


def test_against_the_paper():
    cfg = ActionAreaConfig()
    _, t, d = entry("head-on", cfg)
    assert abs(t - 345) <= 10
    assert abs(d - 2.94) <= 0.1
    _, t, _ = entry("overtaking", cfg)
    assert t == 0  # inside from the start, as in the paper
    _, t, _ = entry("crossing stand-on", cfg)
    assert abs(t - 655) <= 5
    # The knots reading enters the head-on area almost two minutes early even with no D_f at all.
    _, t, d = entry("head-on", ActionAreaConfig(speed_unit="kn", d_f_nm=1e-9))
    assert t == pytest.approx(230)
    assert d == pytest.approx(3.62, abs=0.01)


def test_paper_crossing_range_is_not_the_tables_geometry():
    # §4.3.1 gives 3.2 nm at 300 s for the give-way crossing; Table 3 at 14 kn puts the TS 3.49 nm off then.
    os0, goal, ts0, _, ts_speed, _ = TABLE3["crossing give-way"]
    v_os = 14.0 * (np.subtract(goal, os0)) / np.linalg.norm(np.subtract(goal, os0))
    h = 300 / 3600
    assert np.linalg.norm(np.add(ts0, [-ts_speed * h, 0]) - (np.add(os0, v_os * h))) == pytest.approx(3.486, abs=1e-3)
