"""Scripted controllers: the rule-based ship's manoeuvres in the Table 3 encounters, and route following."""

from pathlib import Path

import numpy as np
import pytest

from marine_marl.env import World
from marine_marl.scenario import load_scenario, load_scenario_text
from marine_marl.units import wrap_pi

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def _run(name, steps):
    """OS headings, TS-in-action-area and TS-in-domain flags over ``steps`` steps."""
    w = World([load_scenario(SCENARIOS / f"{name}.yaml")])
    w.reset(0)
    headings, in_area, danger = [], [], []
    w.speed_cmds = []
    for _ in range(steps):
        w.step()
        w.speed_cmds.append(w.command[0, 0, 1])
        headings.append(w.heading[0, 0])
        in_area.append(bool(w.report.in_action_area[0, 0, 1]))
        danger.append(bool(w.report.immediate_danger[0, 0, 1]))
    return w, np.array(headings), np.array(in_area), np.array(danger)


@pytest.mark.parametrize("name", ["table3_head_on", "table3_crossing_give_way"])
def test_colregs_alters_to_starboard_when_giving_way(name):
    w, hdg, in_area, _ = _run(name, 200)
    first = int(np.argmax(in_area))
    before = hdg[first - 1]
    turn = np.degrees(wrap_pi(hdg[first : first + 20] - before))
    assert turn.max() >= 30.0  # readily apparent (Rule 8(b)) ...
    assert turn.min() > -1.0  # ... and to starboard, never to port (Rule 14, 15/16)


def test_head_on_passes_port_to_port():
    w, _, _, _ = _run("table3_head_on", 250)
    # after the TS has passed, the OS is on the TS's east side: both kept the other on their port hand
    assert w.pos[0, 0, 1] > w.pos[0, 1, 1]
    assert w.pos[0, 0, 0] > w.pos[0, 1, 0]


def test_crossing_give_way_passes_astern():
    w = World([load_scenario(SCENARIOS / "table3_crossing_give_way.yaml")])
    w.reset(0)
    crossed = None
    while w.active[0, 0] and crossed is None:
        w.step()
        if w.pos[0, 0, 1] >= w.pos[0, 1, 1]:  # the OS crosses the TS's track (y = 0, TS heading west)
            crossed = w.pos[0, 0, 0] - w.pos[0, 1, 0]
    assert crossed is not None
    assert crossed > 0.0  # east of the westbound TS: astern of it


def test_colregs_stands_on_until_danger():
    w, hdg, in_area, danger = _run("table3_crossing_stand_on", 250)
    first = int(np.argmax(in_area))
    until = int(np.argmax(danger)) if danger.any() else len(hdg)
    assert 0 < first < until - 10
    drift = np.degrees(np.abs(wrap_pi(hdg[first:until] - hdg[first])))
    assert drift.max() < 5.0  # holds course (Rule 17(a)) while the TS is outside the domain
    assert set(w.speed_cmds[first:until]) == {14.0}  # and speed


def test_constant_holds_course_and_speed():
    sc = load_scenario_text(
        "name: c\ndisturbances: {wind: {enabled: true}, waves: {enabled: true}}\nships:\n"
        "  - {id: os, role: own, start: [0, 0], goal: [3, 3], speed_kn: 9, controller: constant}\n"
    )
    w = World([sc])
    w.reset(0)
    for _ in range(100):
        w.step()
    assert abs(np.degrees(wrap_pi(w.heading[0, 0] - np.radians(45.0)))) < 1.0
    assert w.sog_kn[0, 0] == pytest.approx(9.0, abs=0.2)


def test_waypoints_follow_the_route():
    sc = load_scenario_text(
        "name: w\nships:\n  - {id: os, role: own, start: [0, 0], waypoints: [[0, 1], [1, 1]],"
        " goal: [1, 0], speed_kn: 10, controller: waypoints}\n"
    )
    w = World([sc])
    w.reset(0)
    passed = []
    while w.active[0, 0]:
        w.step()
        passed.append((np.hypot(*(w.pos[0, 0] - [0, 1])) < 0.25, np.hypot(*(w.pos[0, 0] - [1, 1])) < 0.25))
    assert w.outcome[0, 0] == 1  # reached the goal
    assert any(p[0] for p in passed)  # by way of the first waypoint
    assert any(p[1] for p in passed)  # and of the second
