"""Generated training and evaluation waters: determinism, clearances, reachability, encounters, files."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from click.testing import CliRunner
from pydantic import ValidationError

from marine_marl.cli import main
from marine_marl.env.training import TrainingWatersConfig, training_env
from marine_marl.errors import InputError
from marine_marl.scenario import load_scenario
from marine_marl.scenario.generate import (
    GeneratorConfig,
    GoalConfig,
    GoalSampler,
    WatersConfig,
    eval_set,
    generate_scenario,
    generate_waters,
    meet_again,
    sample_goal,
    water_route,
    write_scenario,
)
from marine_marl.scenario.generate.goals import goal_sampler
from marine_marl.scenario.generate.waters import drawn_waters

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
D_COL = 0.136
SEEDS = range(12)


@pytest.fixture(scope="module")
def scenarios():
    return [generate_scenario(s, 6, p) for p in ("train", "eval") for s in SEEDS]


def os_route(sc):
    return water_route(sc.chart(), sc.own_ship.start, sc.own_ship.goal)


def test_same_seed_same_scenario():
    a = generate_scenario(7, 4, "train")
    drawn_waters.cache_clear()  # rebuild the waters from scratch, not from the cache
    b = generate_scenario(7, 4, "train")
    assert a.chart() is not b.chart()
    assert shapely.equals_exact(a.chart().water, b.chart().water, 0.0)
    assert a.model_dump() == b.model_dump()


def test_purposes_and_seeds_give_different_waters():
    waters = [generate_waters(s, p).water for p in ("train", "eval") for s in range(6)]
    for i in range(len(waters)):
        for j in range(i):
            assert waters[i].symmetric_difference(waters[j]).area > 1.0  # nm², of a 64 nm² box


def test_waters_are_one_restricted_body(scenarios):
    cfg = WatersConfig()
    for sc in scenarios:
        chart = sc.chart()
        assert chart.water.geom_type == "Polygon"  # one connected body
        assert chart.water.is_valid
        land = 1.0 - chart.water.area / chart.box.area
        assert cfg.land_fraction[0] <= land <= cfg.land_fraction[1]
        assert sc.map is None
        assert chart.source is None
        assert chart.name.startswith("generated_")


def test_mixes_shores_islands_and_channels():
    kinds = " ".join(generate_scenario(s, 0).description for s in range(20))
    for word in ("shore", "islands", "channel"):
        assert word in kinds


def test_starts_and_goals_in_water_with_clearance(scenarios):
    for sc in scenarios:
        chart = sc.chart()
        for ship in sc.ships:
            for p in (ship.start, ship.goal):
                assert chart.is_water(*p), (sc.name, ship.id)
                assert chart.distance_to_land(*p) > 0.25, (sc.name, ship.id)


def test_os_goal_in_range_and_reachable(scenarios):
    lo, hi = GeneratorConfig().os_goal.min_nm, GeneratorConfig().os_goal.max_nm
    blocked = 0
    for sc in scenarios:
        os, chart = sc.own_ship, sc.chart()
        assert (os.id, os.role, os.controller, os.speed_kn) == ("os", "own", "external", 14.0)
        assert lo <= math.dist(os.start, os.goal) <= hi
        route = shapely.LineString(os_route(sc))  # a route exists, in water, clear of grounding
        assert chart.water.covers(route)
        assert route.distance(chart.water.boundary) > D_COL
        assert math.isclose(
            os.heading_deg, math.degrees(math.atan2(*np.subtract(route.coords[1], os.start))) % 360, abs_tol=0.01
        )  # sails off along the route's first leg
        blocked += not chart.segment_clear(os.start, os.goal)
    assert blocked >= len(scenarios) // 4  # the straight line is often blocked by land: that is the point


def test_ts_routes_clear_and_meet_the_os_route(scenarios):
    for sc in scenarios:
        chart, route = sc.chart(), shapely.LineString(os_route(sc))
        for ts in sc.ships[1:]:
            assert ts.role == "target"
            assert ts.controller == "constant"
            assert 2.0 <= ts.speed_kn <= 10.0
            assert chart.segment_clearance(ts.start, ts.goal) > 0.25
            assert shapely.LineString([ts.start, ts.goal]).distance(route) < 1.0
        assert [s.id for s in sc.ships] == ["os", *(f"ts{k}" for k in range(1, 7))]


def test_ships_start_apart_and_stay_apart_at_first(scenarios):
    cfg = GeneratorConfig()
    t = np.linspace(0.0, cfg.clear_start_s / 3600.0, 61)  # h
    for sc in scenarios:
        p0 = np.array([s.start for s in sc.ships])
        psi = np.radians([s.heading_deg for s in sc.ships])
        v = np.column_stack([np.sin(psi), np.cos(psi)]) * np.array([s.speed_kn for s in sc.ships])[:, None]
        pos = p0[None] + t[:, None, None] * v[None]  # (T, N, 2), straight at start speeds
        gap = np.linalg.norm(pos[:, :, None] - pos[:, None], axis=-1)
        gap[:, np.eye(len(p0), dtype=bool)] = np.inf
        assert gap[0].min() > 3 * D_COL, sc.name
        assert gap.min() > 3 * D_COL - 1e-3, sc.name


# course difference TS - OS (deg, in -180..180) that each encounter allows
ENCOUNTER_DIFF = {
    "head_on": lambda d: abs(d) >= 170.0,
    "overtaking": lambda d: abs(d) <= 10.0,
    "crossing_give_way": lambda d: -135.0 <= d <= -45.0,  # from starboard, heading to port
    "crossing_stand_on": lambda d: 45.0 <= d <= 135.0,
}


@pytest.mark.parametrize("encounter", sorted(ENCOUNTER_DIFF))
def test_encounter_geometry(encounter):
    cfg = GeneratorConfig(encounters={encounter: 1.0})
    for seed in range(4):
        sc = generate_scenario(seed, 3, "train", cfg)
        route = os_route(sc)
        for ts in sc.ships[1:]:
            line = shapely.LineString([ts.start, ts.goal])
            # the OS's course on the legs the TS's route meets (within rounding)
            diffs = [
                (ts.heading_deg - math.degrees(math.atan2(*(route[k + 1] - route[k]))) + 180.0) % 360.0 - 180.0
                for k in range(len(route) - 1)
                if shapely.LineString(route[k : k + 2]).distance(line) < 1e-3
            ]
            assert any(map(ENCOUNTER_DIFF[encounter], diffs)), (seed, ts.id, diffs)
            if encounter == "overtaking":
                assert ts.speed_kn <= 0.6 * 14.0 + 1e-9


def test_controller_mix_and_weather_switch():
    cfg = GeneratorConfig(ts_controllers={"constant": 1.0, "colregs": 1.0}, weather=True)
    ships = [s for seed in range(4) for s in generate_scenario(seed, 4, "train", cfg).ships[1:]]
    assert {s.controller for s in ships} == {"constant", "colregs"}
    sc = generate_scenario(0, 2, "train", cfg)
    assert sc.disturbances.wind.enabled
    assert sc.disturbances.waves.enabled
    assert not generate_scenario(0, 2).disturbances.wind.enabled  # training is in still water (§4.1)
    with pytest.raises(ValidationError):
        GeneratorConfig(ts_controllers={"nonsense": 1.0})
    with pytest.raises(ValidationError):
        GeneratorConfig(encounters={"sideways": 1.0})


def test_sample_goal_in_scope_and_reachable(scenarios):
    cfg = GoalConfig()
    rng = np.random.default_rng(1)
    for sc in scenarios[::4]:
        chart, pos = sc.chart(), np.array(sc.own_ship.goal)
        for _ in range(20):
            goal = sample_goal(chart, pos, rng)
            assert chart.distance_to_land(*goal) > cfg.clearance_nm
            assert cfg.min_nm <= math.dist(pos, goal) <= cfg.max_nm
            assert water_route(chart, pos, goal, cfg.reach_clearance_nm) is not None
            pos = np.array(goal)  # the ship arrives and sails on (§4.2)


def test_sample_goal_is_cached_and_falls_back():
    chart = generate_waters(2)
    assert goal_sampler(chart) is goal_sampler(chart)
    far = GoalConfig(min_nm=30.0, max_nm=31.0)  # nothing in the box is that far: the nearest valid point instead
    goal = sample_goal(
        chart,
        (0.0, 0.0) if chart.is_water(0, 0) else chart.water.representative_point().coords[0],
        np.random.default_rng(0),
        far,
    )
    assert chart.distance_to_land(*goal) > far.clearance_nm


def test_reachability_follows_the_water_parts():
    sampler = GoalSampler(generate_waters(1, "train"))
    part = sampler.parts[0]
    inside = part.representative_point().coords[0]
    assert sampler.part_of(inside) == 0
    for goal in sampler.candidates(inside, np.random.default_rng(0)):
        assert part.contains(shapely.Point(goal))


def test_written_scenario_reloads_and_validates(tmp_path):
    sc = generate_scenario(4, 4, "eval", GeneratorConfig(weather=True))
    path = write_scenario(sc, tmp_path / "gen.yaml")
    doc = json.loads(path.with_suffix(".geojson").read_text())
    assert doc["type"] == "FeatureCollection"
    assert {f["properties"]["level"] for f in doc["features"]} == {1}
    back = load_scenario(path)  # the loader's checks: water, clearance, separation, controllers
    assert [s.model_dump() for s in back.ships] == [s.model_dump() for s in sc.ships]
    assert back.disturbances == sc.disturbances
    assert back.map == "gen.geojson"
    assert back.chart().water.symmetric_difference(sc.chart().water).area < 1e-3  # nm²: the same waters
    result = CliRunner().invoke(main, ["scenario", "validate", str(path)])
    assert result.exit_code == 0, result.output


def test_generated_waters_are_not_the_verification_charts(scenarios):
    charts = {load_scenario(p).chart().name: load_scenario(p).chart() for p in sorted(SCENARIOS.glob("table[456]*"))}
    assert len(charts) == 3
    for sc in scenarios[::6]:
        water = sc.chart().water
        for real in charts.values():
            assert water.symmetric_difference(real.water.intersection(sc.chart().box)).area > 1.0


def test_eval_set_shares_waters_across_ts_counts():
    bench = eval_set(2, ts_counts=(2, 4))
    assert [len(s.ships) - 1 for s in bench] == [2, 4, 2, 4]
    assert bench[0].chart() is bench[1].chart()
    assert bench[0].chart() is not bench[2].chart()
    assert all(s.name.startswith("gen_eval_") for s in bench)
    assert bench[0].own_ship == bench[1].own_ship  # same OS placement; the TSs are what grows


def test_world_starts_without_collisions():
    from marine_marl.env.world import Outcome, World

    world = World([generate_scenario(s, 6) for s in range(4)])
    world.reset(seed=0)
    driven = np.zeros((world.n_envs, world.n_ships), bool)
    driven[np.arange(world.n_envs), world.own] = True
    actions = np.zeros((world.n_envs, world.n_ships, 2))
    actions[..., 1] = 14.0
    for _ in range(10):  # 50 s, the OS holding its first leg
        world.step(actions, driven)
    assert (world.outcome == Outcome.RUNNING).all()


def test_meet_again_puts_a_ts_on_a_collision_course_with_the_os(scenarios):
    cfg = GeneratorConfig()
    rng, met = np.random.default_rng(0), 0
    for sc in scenarios:
        chart, route = sc.chart(), os_route(sc)
        pos, ahead = np.asarray(route[0]), float(np.hypot(*(route[1] - route[0])))  # down the route's first leg
        course = math.atan2(*(route[1] - route[0]))
        os_vel = 14.0 * np.array([math.sin(course), math.cos(course)])
        if ahead < cfg.os_goal.min_nm:
            assert meet_again(chart, rng, pos, course, ahead, [(pos, os_vel)], cfg) is None
            continue
        track = meet_again(chart, rng, pos, course, ahead, [(pos, os_vel)], cfg)
        if track is None:
            continue
        start, goal, speed = track
        assert chart.segment_clearance(start, goal) > cfg.ts_route_clearance_nm
        assert 2.0 <= speed <= 10.0
        t, miss = _straight_cpa(pos, os_vel, start, goal, speed)
        assert t > 0
        assert miss < 1e-3
        assert 14.0 * t <= ahead + 1e-9  # they meet within the line ahead
        met += 1
    assert met >= 15, met


def _straight_cpa(os_pos, os_vel, ts_start, ts_goal, ts_speed):
    """Time (h) and distance (nm) of the closest approach of the OS and a TS that both sail straight: a meeting has a
    distance of nil, up to the 1e-4 nm rounding of the TS's start."""
    dp = ts_start - os_pos
    dv = ts_speed * (ts_goal - ts_start) / np.hypot(*(ts_goal - ts_start)) - os_vel
    t = -(dp @ dv) / (dv @ dv)
    return t, float(np.hypot(*(dp + dv * t)))


def test_training_waters_place_traffic_on_the_own_ships_present_course():
    assert training_env(TrainingWatersConfig(n_envs=2, ts_counts=(2,)), seed=0).world.hooks.ts_placer is None
    env = training_env(TrainingWatersConfig(n_envs=4, ts_counts=(2,), ts_arrival_s=5.0), seed=0)  # enter at once
    env.reset(0)
    w, met = env.world, 0
    assert w.active.sum() == 4 + sum(w.active[b, 1] for b in range(4))  # entered on the first step or offstage
    for b in range(w.n_envs):
        track = w.hooks.ts_placer(b, 1, w)
        if track is not None:
            own = w.own[b]
            os_vel = 14.0 * np.array([math.sin(w.heading[b, own]), math.cos(w.heading[b, own])])
            t, miss = _straight_cpa(w.pos[b, own], os_vel, *track)
            assert t > 0
            assert miss < 1e-3
            assert 14.0 * t <= w.d_goal[b, own]
            met += 1
    assert met >= 2, met


def test_training_waters_can_start_each_episode_from_a_new_placement():
    def starts(env, seed):
        env.reset(seed)
        return env.world.pos.copy(), env.world.goal.copy()

    fixed = training_env(TrainingWatersConfig(n_envs=3, ts_counts=(2,)), seed=0)
    assert np.array_equal(starts(fixed, 0)[0], starts(fixed, 1)[0])  # the paper's: one start per waters
    env = training_env(TrainingWatersConfig(n_envs=3, ts_counts=(2,), new_ships=True), seed=0)
    w = env.world
    (p0, g0), (p1, _) = starts(env, 0), starts(env, 1)
    assert np.array_equal(starts(env, 0)[0], p0)  # drawn from the env's stream: the same seed, the same ships
    assert (np.hypot(*(p0 - p1).transpose(2, 0, 1)) > 0.1).all()  # every ship somewhere else
    for b in range(w.n_envs):
        chart = w.charts[w.chart_id[b]]  # the env's own waters, kept
        assert w.chart_id[b] == b
        assert (chart.distance_to_land(p0[b, :, 0], p0[b, :, 1]) > 0).all()
    starts(env, 0)
    w.needs_reset[1] = True  # env 1's episode ended: the next step restarts it, with new ships
    env.step(np.zeros((3, 2), np.float32))
    assert (np.hypot(*(w.pos[1] - p0[1]).T) > 0.1).all()
    assert np.array_equal(w.goal[1], w.scenario_goal[1])
    assert not np.array_equal(w.goal[1], g0[1])


def test_training_waters_can_be_windows_of_real_shoreline(tmp_path):
    folder = Path(__file__).resolve().parent.parent / "maps" / "training"
    env = training_env(TrainingWatersConfig(n_envs=4, ts_counts=(3,), chart_share=1.0, chart_waters=str(folder)), 0)
    windows = {w["name"] for w in json.loads((folder / "index.json").read_text())["waters"]}
    for sc in env.world.scenarios:
        chart = sc.chart()
        assert chart.name in windows
        assert Path(chart.source).parent == folder  # a window of real shoreline
        assert [s.id for s in sc.ships] == ["os", "ts1", "ts2", "ts3"]
        starts = np.array([s.start for s in sc.ships])
        assert (chart.distance_to_land(starts[:, 0], starts[:, 1]) > 0.25).all()
    generated = training_env(TrainingWatersConfig(n_envs=4, ts_counts=(3,)), seed=0)
    assert all(sc.name.startswith("gen_train_") for sc in generated.world.scenarios)
    with pytest.raises(InputError) as e:
        training_env(TrainingWatersConfig(n_envs=2, chart_share=0.5, chart_waters=str(tmp_path)), seed=0)
    assert str(tmp_path / "index.json") in str(e.value)
    assert "waters.chart_waters" in str(e.value)


def test_training_waters_can_be_open_water():
    cfg = TrainingWatersConfig(n_envs=6, ts_counts=(2,), new_ships=True)
    plain = training_env(cfg, seed=0).world
    w = training_env(cfg.model_copy(update={"open_share": 0.5}), seed=0).world
    open_envs = [b for b in range(w.n_envs) if w.charts[w.chart_id[b]].name == "open_water"]
    assert 0 < len(open_envs) < w.n_envs  # about half, drawn per env
    chart = w.charts[w.chart_id[open_envs[0]]]
    assert chart.land.is_empty
    assert chart.box.area == pytest.approx(8.0 * 8.0)  # the generator's box, no land
    assert len({w.chart_id[b] for b in open_envs}) == 1  # one chart shared
    closed = [b for b in range(w.n_envs) if b not in open_envs]
    assert np.array_equal(w.start[closed], plain.start[closed])  # the other envs keep their waters and ships
    w.reset(0)
    assert (w.radar[open_envs, 0] > 0.0).all()  # ships placed in it, in water
