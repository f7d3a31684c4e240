"""Voyage plans: route points in sight, the route point steered for, the distance to go, the generator's waypoints."""

import math

import numpy as np
import pytest
import shapely

from marine_marl.env import World
from marine_marl.env.hooks import WorldHooks
from marine_marl.geo.chart import Chart
from marine_marl.geo.projection import LocalProjection
from marine_marl.scenario import load_scenario_text
from marine_marl.scenario.generate import GeneratorConfig, generate_scenario, water_route
from marine_marl.scenario.schema import Ship
from marine_marl.units import NM

D_COL = 0.136


def _square_island():
    """A 1 nm square island centred on the origin, in an 8 nm box."""
    box = shapely.box(-4.0, -4.0, 4.0, 4.0)
    return Chart(
        "square", water=box.difference(shapely.box(-0.5, -0.5, 0.5, 0.5)), box=box, projection=LocalProjection(0.0, 0.0)
    )


def _in_sight(chart, pos, route, idx=0, active=True, clearance=0.05):
    route = np.asarray(route, float)[None, None]
    return int(
        chart.segment_grid(0.25).farthest_in_sight(
            0,
            np.array([[pos]], float),
            route,
            np.array([[idx]]),
            np.array([[route.shape[2]]]),
            np.array([[active]]),
            clearance,
        )[0, 0]
    )


def test_a_route_point_is_in_sight_when_the_track_to_it_keeps_clear_of_land():
    chart = _square_island()
    # a track along y = 0.6 runs 0.1 nm above the island's top: clear by 0.05 nm, not by 0.15
    assert _in_sight(chart, (-2.0, 0.6), [(-1.0, 0.6), (2.0, 0.6)], clearance=0.05) == 1
    assert _in_sight(chart, (-2.0, 0.6), [(-1.0, 0.6), (2.0, 0.6)], clearance=0.15) == 0
    # the farthest in sight wins: (2, -2) lies behind the island (the line crosses x = -0.5 at y = -0.375)
    assert _in_sight(chart, (-2.0, 0.6), [(-1.0, 0.6), (2.0, 0.6), (2.0, -2.0)]) == 1
    assert _in_sight(chart, (1.5, 0.6), [(-1.0, 0.6), (2.0, 0.6), (2.0, -2.0)], idx=1) == 2  # round the corner
    # never back along the route, and an ended ship keeps its point
    assert _in_sight(chart, (-2.0, 0.6), [(-1.0, 0.6), (2.0, 0.6), (2.0, -2.0)], idx=2) == 2
    assert _in_sight(chart, (-2.0, 0.6), [(-1.0, 0.6), (2.0, 0.6)], active=False) == 0


def test_an_islet_narrower_than_the_clearance_blocks_the_sight():
    """An islet 0.1 nm across, 0.05 nm beside the track, lies wholly inside a 0.2 nm corridor: no line drawn along the
    track need touch it, yet it is within the clearance (the b46 benchmark grounding of 2026-12-18)."""
    box = shapely.box(-4.0, -4.0, 4.0, 4.0)
    islet = shapely.box(0.0, 0.0, 0.1, 0.1)
    chart = Chart("islet", water=box.difference(islet), box=box, projection=LocalProjection(0.0, 0.0))
    track = [(2.0, 0.15)]
    assert _in_sight(chart, (-2.0, 0.15), track, idx=-1, clearance=0.2) == -1
    assert _in_sight(chart, (-2.0, 0.15), track, idx=-1, clearance=0.04) == 0
    # the clearance holds round the track's end too: 0.05 nm short of the islet's west side
    assert _in_sight(chart, (-2.0, 0.05), [(-0.05, 0.05)], idx=-1, clearance=0.04) == 0
    assert _in_sight(chart, (-2.0, 0.05), [(-0.05, 0.05)], idx=-1, clearance=0.06) == -1


def _routed(in_sight: bool):
    flag = ", waypoints_in_sight: true" if in_sight else ""
    return load_scenario_text(
        "name: r\nships:\n  - {id: os, role: own, start: [0, 0], waypoints: [[0, 1], [1, 1]],"
        f" goal: [1, 0], speed_kn: 10, controller: external{flag}}}\n"
    )


def test_the_observation_steers_for_the_route_point_and_the_reward_counts_the_distance_to_go():
    w = World([_routed(False)])
    obs = w.reset(0)
    n = w.n_lines
    # each point in turn: (0, 1) dead ahead, 1 nm off; 3 nm to go by way of (1, 1); the goal itself 1 nm east
    assert obs[0, 0, n + 2] == pytest.approx(0.0, abs=1e-9)
    assert obs[0, 0, n + 3] == pytest.approx(1.0)
    assert w.d_to_go[0, 0] == pytest.approx(3.0)
    assert w.d_goal[0, 0] == pytest.approx(1.0)
    before = w.d_to_go[0, 0]
    res = w.step(np.array([[[0.0, 10.0]]]), driven=np.ones((1, 1), bool))
    assert w.route_idx[0, 0] == 0
    beta = w.cfg.rewards.beta * NM  # Eq. 19 in metres, on the distance to go along the route
    assert res.rewards.guided[0, 0] == pytest.approx(beta * (w.d_to_go[0, 0] - before))
    assert w.d_to_go[0, 0] == pytest.approx(math.dist(w.pos[0, 0], (0, 1)) + 2.0)
    # in sight, the goal is steered for at once: 90° to starboard, 1 nm, and that is all there is to go
    w = World([_routed(True)])
    obs = w.reset(0)
    assert w.route_idx[0, 0] == 2
    assert obs[0, 0, n + 2] == pytest.approx(90.0)
    assert obs[0, 0, n + 3] == pytest.approx(1.0)
    assert w.d_to_go[0, 0] == pytest.approx(1.0)


def test_a_new_placement_may_bring_a_longer_route():
    def placer(b, world):
        return [
            Ship(
                id="os",
                role="own",
                start=(0, 0),
                waypoints=[(0, 1), (1, 1)],
                goal=(1, 0),
                speed_kn=10,
                controller="external",
            )
        ]

    scenario = load_scenario_text(
        "name: p\nships:\n  - {id: os, role: own, start: [0, 0], goal: [0, 2], speed_kn: 10, controller: external}\n"
    )
    assert World([scenario]).route.shape[2] == 1
    w = World([scenario], hooks=WorldHooks(ship_placer=placer))
    w.reset(0)
    assert w.route.shape[2] == 3
    assert w.route_len[0, 0] == 3
    assert np.array_equal(w.target[0, 0], (0, 1))
    assert w.d_to_go[0, 0] == pytest.approx(3.0)


def test_the_generator_can_give_the_os_its_route_as_waypoints():
    cfg = GeneratorConfig(os_waypoints=True)
    with_turns = 0
    for seed in range(12):
        plain, routed = generate_scenario(seed, 2, "eval"), generate_scenario(seed, 2, "eval", cfg)
        assert plain.own_ship.waypoints == []
        assert not plain.own_ship.waypoints_in_sight
        own, chart = routed.own_ship, routed.chart()
        assert [s.start for s in routed.ships] == [s.start for s in plain.ships]  # the same ships, and a plan
        route = water_route(chart, own.start, own.goal, cfg.os_goal.reach_clearance_nm, cfg.route_cell_nm)
        assert np.allclose(own.waypoints, route[1:-1], atol=5e-5) if len(route) > 2 else own.waypoints == []
        assert own.waypoints_in_sight == bool(own.waypoints)
        if own.waypoints:
            with_turns += 1
            assert (chart.distance_to_land(*np.array(own.waypoints).T) > D_COL).all()
    assert with_turns >= 3  # blocked straight lines are common in these waters
