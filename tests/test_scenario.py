"""Scenario loading: normalisation, and a located, clear error for every kind of bad input."""

import json
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scenario_text import GOOD, load, only_error

from marine_marl.errors import MarineMarlError, ScenarioError
from marine_marl.scenario import load_scenario, load_scenario_text

MAPS = Path(__file__).resolve().parent.parent / "maps"


def test_defaults_and_heading_toward_goal():
    sc = load(GOOD)
    assert (sc.dt_s, sc.max_steps, sc.collision_distance_nm, sc.goal_distance_nm) == (5.0, 1000, 0.136, 0.12)
    assert sc.ships[0].heading_deg == 0.0
    assert sc.ships[1].heading_deg == 180.0
    assert not sc.disturbances.wind.enabled


def test_heading_is_compass_clockwise_from_north():
    sc = load(GOOD.replace("goal: [0.0, 3.0]", "goal: [-1.0, -2.0]"))
    assert sc.ships[0].heading_deg == pytest.approx(270.0)


def test_waypoints_end_in_the_goal():
    sc = load(GOOD.replace("goal: [0.0, 3.0]", "waypoints: [[1.0, 0.0], [0.0, 3.0]]"))
    os_ = sc.ships[0]
    assert os_.goal == (0.0, 3.0)
    assert os_.waypoints == [(1.0, 0.0)]
    assert os_.heading_deg == pytest.approx(26.565051, abs=1e-5)  # toward (1, 0) from (0, -2)


def test_unknown_key():
    err = only_error(GOOD.replace("    speed_kn: 14.0", "    speed_kn: 14.0\n    sped_kn: 3"))
    assert (err.key, err.line, err.problem) == ("ships[0].sped_kn", 8, "unknown key")


def test_wrong_type_names_the_unit():
    err = only_error(GOOD.replace("speed_kn: 14.0", "speed_kn: 14 m/s"))
    assert err.key == "ships[0].speed_kn"
    assert err.line == 7
    assert "knots" in err.problem
    assert "14 m/s" in err.problem


def test_missing_required_key():
    err = only_error(GOOD.replace("    start: [0.0, -2.0]\n", "", 1))
    assert (err.key, err.problem) == ("ships[0].start", "required key is missing")
    assert err.line == 3


def test_speed_above_vessel_maximum():
    err = only_error(GOOD.replace("speed_kn: 14.0", "speed_kn: 25.0"))
    assert err.key == "ships[0].speed_kn"
    assert "maximum" in err.problem
    assert "20" in err.problem


def test_unknown_vessel_type():
    err = only_error(GOOD.replace("    speed_kn: 14.0", "    speed_kn: 14.0\n    vessel: tanker9000"))
    assert err.key == "ships[0].vessel"
    assert "tanker9000" in err.problem
    assert "usv7m" in err.problem


def test_unknown_controller():
    err = only_error(GOOD.replace("    speed_kn: 14.0", "    speed_kn: 14.0\n    controller: autopilot"))
    assert err.key == "ships[0].controller"
    assert "autopilot" in err.problem
    assert "colregs" in err.problem


def test_missing_policy_checkpoint():
    err = only_error(GOOD.replace("    speed_kn: 14.0", "    speed_kn: 14.0\n    controller: policy:nope.pt"))
    assert err.key == "ships[0].controller"
    assert "nope.pt" in err.problem


def test_ships_starting_in_collision():
    err = only_error(GOOD.replace("start: [0.0, 3.0]", "start: [0.1, -2.0]"))
    assert err.key == "ships[1].start"
    assert "collision distance" in err.problem


def test_start_outside_the_chart():
    err = only_error(GOOD.replace("start: [0.0, -2.0]", "start: [0.0, -12.0]"))
    assert err.key == "ships[0].start"
    assert "outside the chart" in err.problem


def _map_scenario(tmp_path, start, goal=(0.0, 0.3), map_name="chart.geojson"):
    # A 0.1 deg box at the equator with a land square in its east half.
    doc = {
        "type": "FeatureCollection",
        "bbox": [0.0, 0.0, 0.1, 0.1],
        "features": [
            {
                "type": "Feature",
                "properties": {"level": 1},
                "geometry": {
                    "type": "Polygon",
                    "coordinates": [[[0.06, 0.0], [0.1, 0.0], [0.1, 0.1], [0.06, 0.1], [0.06, 0.0]]],
                },
            }
        ],
    }
    (tmp_path / "chart.geojson").write_text(json.dumps(doc))
    return f"""\
name: m
map: {map_name}
origin: {{lat: 0.05, lon: 0.05}}
ships:
  - id: os
    role: own
    start: {list(start)}
    goal: {list(goal)}
    speed_kn: 10
"""


def test_start_on_land(tmp_path):
    err = only_error(_map_scenario(tmp_path, start=(1.5, 0.0)), base_dir=tmp_path)
    assert err.key == "ships[0].start"
    assert "on land" in err.problem
    assert err.line == 7


def test_goal_on_land(tmp_path):
    err = only_error(_map_scenario(tmp_path, start=(-1.0, 0.0), goal=(2.0, 0.0)), base_dir=tmp_path)
    assert err.key == "ships[0].goal"
    assert "on land" in err.problem


def test_start_grounded_near_shore(tmp_path):
    err = only_error(_map_scenario(tmp_path, start=(0.55, 0.0)), base_dir=tmp_path)  # shore at x ~ 0.6 nm
    assert err.key == "ships[0].start"
    assert "grounded" in err.problem


def test_map_scenario_loads(tmp_path):
    sc = load(_map_scenario(tmp_path, start=(-1.0, 0.0)), base_dir=tmp_path)
    assert sc.chart().is_water(-1.0, 0.0)


def test_missing_map_file(tmp_path):
    err = only_error(_map_scenario(tmp_path, start=(-1.0, 0.0), map_name="gone.geojson"), base_dir=tmp_path)
    assert err.key == "map"
    assert "not found" in err.problem
    assert "gone.geojson" in err.problem


def test_malformed_geojson(tmp_path):
    (tmp_path / "broken.geojson").write_text('{"type": "FeatureCollection", "features": [')
    err = only_error(_map_scenario(tmp_path, start=(-1.0, 0.0), map_name="broken.geojson"), base_dir=tmp_path)
    assert err.key == "map"
    assert "JSON" in err.problem
    assert "broken.geojson" in err.problem


def test_invalid_yaml_has_a_line():
    err = only_error(GOOD.replace("    role: own", "    role: [own"))
    assert "invalid YAML" in err.problem
    assert err.line is not None
    assert err.file == "t.yaml"


def test_duplicate_key_is_reported():
    with pytest.raises(ScenarioError) as e:
        load(GOOD.replace("    speed_kn: 14.0", "    speed_kn: 14.0\n    speed_kn: 12.0"))
    assert any(x.problem == "duplicate key" and x.key == "ships[0].speed_kn" for x in e.value.errors)


def test_every_problem_is_reported_not_just_the_first():
    text = GOOD.replace("speed_kn: 14.0", "speed_kn: 25.0").replace("speed_kn: 7.0", "speed_kn: 7\n    bogus: 1")
    with pytest.raises(ScenarioError) as e:
        load(text)
    keys = {x.key for x in e.value.errors}
    assert "ships[1].bogus" in keys  # schema errors come first; semantic ones after the schema passes


def test_exactly_one_own_ship():
    err = only_error(GOOD.replace("role: target", "role: own"))
    assert "exactly one" in err.problem


def test_unreadable_file(tmp_path):
    with pytest.raises(ScenarioError) as e:
        load_scenario(tmp_path / "missing.yaml")
    assert "missing.yaml" in str(e.value)


# Documents built from scenario-like keys and arbitrary values: the loader loads them or raises its own error.
KEYS = [
    "name",
    "ships",
    "map",
    "origin",
    "dt_s",
    "max_steps",
    "id",
    "role",
    "start",
    "goal",
    "speed_kn",
    "heading_deg",
    "controller",
    "vessel",
    "waypoints",
    "disturbances",
    "wind",
    "enabled",
    "lat",
    "lon",
]
leaf = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True),
    st.text(max_size=8),
    st.sampled_from(["own", "target", "usv7m", "constant", "os", "ts1"]),
)
documents = st.recursive(
    leaf,
    lambda kids: st.one_of(st.lists(kids, max_size=4), st.dictionaries(st.sampled_from(KEYS), kids, max_size=6)),
    max_leaves=25,
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(doc=documents)
def test_random_documents_load_or_raise_our_error(doc):
    try:
        load_scenario_text(yaml.safe_dump(doc), file="random.yaml")
    except MarineMarlError:
        pass


@settings(max_examples=200, deadline=None)
@given(text=st.text(max_size=200))
def test_random_text_loads_or_raises_our_error(text):
    try:
        load_scenario_text(text, file="random.yaml")
    except MarineMarlError:
        pass


@pytest.mark.parametrize(
    "path", sorted((Path(__file__).resolve().parent.parent / "scenarios").glob("*.yaml")), ids=lambda p: p.stem
)
def test_shipped_scenarios_are_valid(path):
    sc = load_scenario(path)
    chart = sc.chart()
    for ship in sc.ships:
        for p in (ship.start, *ship.route):
            assert chart.distance_to_land(*p) > sc.collision_distance_nm, (ship.id, p)
        if sc.map:  # every straight start->goal route stays in water, 0.25 nm from land (maps/choose_origins.py)
            assert chart.segment_clearance(ship.start, ship.goal) > 0.25, ship.id
