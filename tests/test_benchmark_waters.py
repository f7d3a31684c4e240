"""The chart-derived benchmark waters (maps/benchmark, scenarios/benchmark): real GSHHG windows away from the
verification regions, with 2-, 4- and 6-TS scenarios whose ships are placed as the generator places them."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from marine_marl.scenario import load_scenario
from marine_marl.scenario.generate import GeneratorConfig, place_ships, water_route

ROOT = Path(__file__).resolve().parent.parent
MAPS = ROOT / "maps" / "benchmark"
SCENARIOS = ROOT / "scenarios" / "benchmark"
TS_COUNTS = (2, 4, 6)
D_COL = 0.136
CLEARANCE_NM = 0.25
MIN_SEPARATION_KM = 250.0  # as maps/build_benchmark_waters.py
VERIFICATION = {  # lon_min, lat_min, lon_max, lat_max (the verification charts, maps/README.md)
    "nanjing_zhenjiang": (118.55, 31.85, 119.75, 32.45),
    "quanzhou": (118.45, 24.50, 119.10, 25.10),
    "zhanjiang": (110.10, 20.80, 110.80, 21.50),
}
SAMPLE = range(0, 50, 7)  # waters whose scenarios are checked in full


@pytest.fixture(scope="module")
def index():
    return json.loads((MAPS / "index.json").read_text())["waters"]


@pytest.fixture(scope="module")
def scenarios(index):
    return {(w["name"], n): load_scenario(SCENARIOS / f"{w['name']}_ts{n}.yaml") for w in index for n in TS_COUNTS}


def _km(a, b):
    (la1, lo1), (la2, lo2) = np.radians(a), np.radians(b)
    h = math.sin((la2 - la1) / 2) ** 2 + math.cos(la1) * math.cos(la2) * math.sin((lo2 - lo1) / 2) ** 2
    return 2.0 * 6371.0 * math.asin(math.sqrt(h))


def test_fifty_charts_and_150_scenario_files(index):
    names = [w["name"] for w in index]
    assert len(names) == len(set(names)) == 50
    assert sorted(p.stem for p in MAPS.glob("*.geojson")) == sorted(names)
    expected = sorted(f"{n}_ts{k}" for n in names for k in TS_COUNTS)
    assert sorted(p.stem for p in SCENARIOS.glob("*.yaml")) == expected
    for w in index:
        assert w["scenarios"] == [f"scenarios/benchmark/{w['name']}_ts{k}.yaml" for k in TS_COUNTS]


def test_every_scenario_validates_and_refers_to_its_chart(index, scenarios):
    by_name = {w["name"]: w for w in index}
    for (name, n_ts), sc in scenarios.items():
        assert sc.map == f"../../maps/benchmark/{name}.geojson"
        assert sc.map_path.resolve() == (MAPS / f"{name}.geojson").resolve()
        assert (sc.origin.lat, sc.origin.lon) == (by_name[name]["origin"]["lat"], by_name[name]["origin"]["lon"])
        assert [s.id for s in sc.ships] == ["os", *(f"ts{k}" for k in range(1, n_ts + 1))]
        assert sc.own_ship.controller == "colregs"
        assert {s.controller for s in sc.ships[1:]} == {"constant"}
        assert not (sc.disturbances.wind.enabled or sc.disturbances.waves.enabled)


def test_charts_are_real_gshhg_windows(index):
    for w in index:
        doc = json.loads((MAPS / f"{w['name']}.geojson").read_text())
        assert doc["type"] == "FeatureCollection"
        assert doc["name"] == w["name"]
        assert doc["bbox"] == w["bbox"]
        lon0, lat0, lon1, lat1 = doc["bbox"]
        assert (lat0 + lat1) / 2 == pytest.approx(w["origin"]["lat"], abs=1e-5)
        assert (lon0 + lon1) / 2 == pytest.approx(w["origin"]["lon"], abs=1e-5)
        side_ns = (lat1 - lat0) * 60.0
        side_ew = (lon1 - lon0) * 60.0 * math.cos(math.radians(w["origin"]["lat"]))
        assert side_ns == pytest.approx(8.0, abs=1e-3)
        assert side_ew == pytest.approx(8.0, abs=0.01)
        vertices = 0
        for f in doc["features"]:
            props = f["properties"]
            assert props["source"].startswith("GSHHG ")
            assert "full resolution" in props["source"]
            assert props["source"] == w["source"]
            assert props["licence"] == "LGPL-3.0-or-later"
            assert props["level"] in (1, 2, 3, 4)
            assert props["kind"] == ("land" if props["level"] % 2 else "water")
            assert isinstance(props["gshhg_id"], int)
            geom = shapely.geometry.shape(f["geometry"])
            assert geom.is_valid
            assert not geom.is_empty
            assert shapely.box(*doc["bbox"]).buffer(1e-6).covers(geom)
            vertices += int(shapely.get_num_coordinates(geom))
        assert vertices >= 100
        assert vertices == w["vertices"]
        assert (MAPS / f"{w['name']}.geojson").stat().st_size <= 300_000


def test_charts_avoid_the_verification_regions_and_are_spread(index):
    for w in index:
        window = shapely.box(*w["bbox"])
        for region, bbox in VERIFICATION.items():
            assert not window.intersects(shapely.box(*bbox)), (w["name"], region)
    centres = [(w["origin"]["lat"], w["origin"]["lon"]) for w in index]
    for i in range(len(centres)):
        for j in range(i):
            assert _km(centres[i], centres[j]) >= MIN_SEPARATION_KM, (index[i]["name"], index[j]["name"])


def test_restricted_water_with_real_shoreline(index, scenarios):
    for w in index:
        chart = scenarios[(w["name"], 2)].chart()
        water = chart.water.area / chart.box.area
        assert 0.25 <= water <= 0.85, w["name"]
        assert chart.land.area > 0.0
        assert chart.source is not None


@pytest.mark.parametrize("k", SAMPLE)
def test_sampled_scenarios_place_ships_as_the_paper(index, scenarios, k):
    name = index[k]["name"]
    for n_ts in TS_COUNTS:
        sc = scenarios[(name, n_ts)]
        chart, own = sc.chart(), sc.own_ship
        for ship in sc.ships:
            for p in (ship.start, ship.goal):
                assert chart.is_water(*p), (sc.name, ship.id)
                assert chart.distance_to_land(*p) > CLEARANCE_NM, (sc.name, ship.id)
        route = water_route(chart, own.start, own.goal)
        assert route is not None, sc.name  # the goal is reachable, 0.2 nm clear of land
        line = shapely.LineString(route)
        assert chart.water.covers(line)
        assert line.distance(chart.water.boundary) > D_COL
        assert line.distance(chart.land) <= 1.0, sc.name  # real shoreline near the route
        starts = np.array([s.start for s in sc.ships])
        for ts in sc.ships[1:]:
            ts_line = shapely.LineString([ts.start, ts.goal])
            assert ts_line.distance(line) < 1.0, (sc.name, ts.id)  # crosses or shares the OS's route
            assert chart.segment_clearance(ts.start, ts.goal) > CLEARANCE_NM
            assert math.dist(ts.start, own.start) > 3 * D_COL
        gaps = np.hypot(*(starts[:, None] - starts[None]).transpose(2, 0, 1))
        assert gaps[~np.eye(len(starts), dtype=bool)].min() > 3 * D_COL


def test_one_os_task_per_water_with_growing_traffic(index, scenarios):
    for w in index:
        ships = [scenarios[(w["name"], n)].ships for n in TS_COUNTS]
        assert ships[1][:3] == ships[0], w["name"]
        assert ships[2][:5] == ships[1], w["name"]


def test_ships_come_from_the_benchmark_seed_space(index, scenarios):
    for k in (0, 25, 49):
        w = index[k]
        sc = scenarios[(w["name"], 4)]
        ships, _ = place_ships(sc.chart(), w["seed"], 4, "benchmark", GeneratorConfig(), os_controller="colregs")
        assert [s.model_dump() for s in ships] == [s.model_dump() for s in sc.ships]


def test_training_windows_share_no_coast_with_the_benchmark(index):
    training = json.loads((ROOT / "maps" / "training" / "index.json").read_text())
    assert training["purpose"] == "train"
    assert len(training["waters"]) == 100
    assert sorted(p.stem for p in (ROOT / "maps" / "training").glob("*.geojson")) == sorted(
        w["name"] for w in training["waters"]
    )
    bench = [(w["origin"]["lat"], w["origin"]["lon"]) for w in index]
    for w in training["waters"]:
        centre = (w["origin"]["lat"], w["origin"]["lon"])
        assert min(_km(centre, c) for c in bench) >= MIN_SEPARATION_KM, w["name"]
        assert not any(shapely.box(*w["bbox"]).intersects(shapely.box(*b)) for b in VERIFICATION.values())
        assert w["scenarios"] == []
        assert w["name"].startswith("t")
