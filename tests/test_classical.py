"""Classical baselines (DWA, APF, VO): each reaches its goal in open water, avoids a head-on TS and keeps off land."""

import numpy as np
import pytest
import shapely

from marine_marl.controllers import CONTROLLER_NAMES, controller_problem, make_controller
from marine_marl.controllers.classical import LandConfig, free_run, land_lines
from marine_marl.env import World
from marine_marl.evaluation.runner import run_episode
from marine_marl.geo.chart import Chart
from marine_marl.geo.projection import LocalProjection
from marine_marl.scenario import load_scenario_text

BASELINES = ("dwa", "apf", "vo")
D_COLLISION = 0.136
OS = "  - {id: os, role: own, start: START, goal: GOAL, speed_kn: 14, controller: constant}\n"
HEAD_ON_TS = (
    "  - {id: ts1, role: target, start: [0, 3], goal: [0, -6], heading_deg: 180, speed_kn: 8, controller: constant}\n"
)


def _scenario(start, goal, extra=""):
    return load_scenario_text("name: t\nships:\n" + OS.replace("START", str(start)).replace("GOAL", str(goal)) + extra)


def _own_steps(ep):
    """Rows of the episode while the own ship sails (and the row it ended on)."""
    return slice(0, int(ep.active[:, 0].sum()) + 1)


@pytest.mark.parametrize("name", BASELINES)
def test_registered(name):
    assert name in CONTROLLER_NAMES
    assert controller_problem(name) is None
    assert make_controller(name, np.array([["usv7m"]])).name == name


@pytest.mark.parametrize("name", BASELINES)
def test_reaches_the_goal_in_open_water(name):
    ep = run_episode(_scenario([0, 0], [0, 3]), {"os": name})
    assert ep.outcome[0] == "goal"
    assert np.abs(ep.pos[_own_steps(ep), 0, 0]).max() < 0.05  # straight there: nothing to avoid


@pytest.mark.parametrize("name", BASELINES)
def test_avoids_a_head_on_ts(name):
    ep = run_episode(_scenario([0, -2], [0, 3], HEAD_ON_TS), {"os": name})
    assert ep.outcome[0] == "goal"
    rows = _own_steps(ep)
    assert ep.range_nm[rows, 0, 1].min() > D_COLLISION
    if name == "vo":  # the COLREGs side: at the closest approach the OS is east of the southbound TS (port to port)
        k = int(np.argmin(ep.range_nm[rows, 0, 1]))
        assert ep.pos[k, 0, 0] > ep.pos[k, 1, 0]


def _behind_island(extra=""):
    """OS heading north for a goal behind a round island of 0.6 nm radius."""
    sc = _scenario([0, -2], [0, 2], extra)
    box = shapely.box(-4.0, -4.0, 4.0, 4.0)
    island = shapely.Point(0.0, 0.0).buffer(0.6)
    return sc.with_chart(Chart("island", water=box.difference(island), box=box, projection=LocalProjection(0.0, 0.0)))


@pytest.mark.parametrize("name", BASELINES)
def test_keeps_off_land(name):
    ep = run_episode(_behind_island(), {"os": name})
    assert ep.outcome[0] == "goal"
    assert ep.land_nm[_own_steps(ep), 0].min() > D_COLLISION


def test_land_lines_leave_out_ship_echoes_and_free_run_sees_land_ahead():
    ts = "  - {id: ts1, role: target, start: [1.5, -2], goal: [1.5, 2], speed_kn: 8, controller: constant}\n"
    w = World([_behind_island(ts)])
    w.reset(0)
    view = w.view()
    land = land_lines(view, LandConfig())
    east = int(np.argmin(np.abs(np.arange(37) * 360 / 37 - 90.0)))  # the line abeam to starboard sees the TS
    assert view.radar_nm[0, 0, east] == pytest.approx(1.5, rel=0.1)
    assert np.isinf(land[0, 0, east])
    assert land[0, 0, 0] == pytest.approx(1.4, abs=0.01)  # the island, dead ahead
    run = free_run(land, np.arange(37) * (2 * np.pi / 37), np.radians([[[0.0, 90.0]]]), 0.2)
    assert run[0, 0, 0] == pytest.approx(1.4, abs=0.01)
    assert np.isinf(run[0, 0, 1])
