"""The scenario commands, and the shipped scenario files against the paper's Tables 3-6."""

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from marine_marl.cli import main

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"

# (start, goal, speed kn) per ship, as printed in the paper; None where the table gives no number.
TABLES = {
    "table3_head_on": {"os": ((0, -2), (0.16, 3.83), None), "ts1": ((0, 3), None, 7.71)},
    "table3_crossing_give_way": {"os": ((0, -4.5), (0.16, 3.78), None), "ts1": ((1.7, 0), None, 7.88)},
    "table3_overtaking": {"os": ((0, -4.5), (0.25, 2), None), "ts1": ((0, -3), None, 4.74)},
    "table3_crossing_stand_on": {"os": ((0, -5), (-0.25, 1.04), None), "ts1": ((-2, 0), None, 9.12)},
    "table4_nanjing_zhenjiang": {
        "os": ((-1.82, -1.31), (0.64, 1.15), None),
        "ts1": ((-1.5, -0.4), (-1, 0.05), 2.93),
        "ts2": ((0, 0), (0.5, 0.6), 3.41),
        "ts3": ((-1.2, 0.9), (-0.6, -0.05), 4.90),
        "ts4": ((-0.4, 0.9), (0.2, 1.4), 3.41),
    },
    "table5_quanzhou": {
        "os": ((1.5, -1.7), (2.3, 3.9), None),
        "ts1": ((3, -2), (1.7, -0.1), 5.02),
        "ts2": ((1, 0), (2.3, 1.3), 4.01),
        "ts3": ((1, 1), (2.2, 3.1), 5.28),
        "ts4": ((2, 1), (1, -1), 4.88),
        "ts5": ((1, 3), (1.4, 1), 4.45),
    },
    "table6_zhanjiang": {
        "os": ((1.32, -4), (3.64, 4.57), None),
        "ts1": ((0.27, -3.33), (-0.63, -2.32), 1.97),
        "ts2": ((0, -0.63), (1.58, 2.48), 5.08),
        "ts3": ((4, 0), (-0.67, -0.55), 6.85),
        "ts4": ((2.65, 1.34), (-1.59, -0.81), 6.93),
        "ts5": ((-1.33, 1.34), (-1.33, 0), 1.95),
        "ts6": ((4, 4.22), (2.66, 3), 2.64),
    },
}
# Table 3 TS headings as each encounter implies: reciprocal, from starboard heading west, same course, from port.
TABLE3_TS_HEADING = {
    "table3_head_on": 180.0,
    "table3_crossing_give_way": 270.0,
    "table3_overtaking": 0.0,
    "table3_crossing_stand_on": 90.0,
}


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.mark.parametrize("name", sorted(TABLES))
def test_show_json_reproduces_the_table(name):
    res = run("scenario", "show", SCENARIOS / f"{name}.yaml", "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    ships = {s["id"]: s for s in doc["ships"]}
    assert set(ships) == set(TABLES[name])
    for sid, (start, goal, speed) in TABLES[name].items():
        assert ships[sid]["start"] == list(start)
        if goal is not None:
            assert ships[sid]["goal"] == list(goal)
        if speed is not None:
            assert ships[sid]["speed_kn"] == speed
        assert ships[sid]["role"] == ("own" if sid == "os" else "target")
    if name in TABLE3_TS_HEADING:
        assert ships["ts1"]["heading_deg"] == TABLE3_TS_HEADING[name]
    assert doc["disturbances"]["wind"]["enabled"]
    assert doc["disturbances"]["waves"]["enabled"]
    assert (doc["dt_s"], doc["max_steps"]) == (5.0, 1000)


def test_validate_all_shipped():
    res = run("scenario", "validate", *sorted(SCENARIOS.glob("*.yaml")))
    assert res.exit_code == 0, res.output
    assert res.output.count("ok: ") == len(list(SCENARIOS.glob("*.yaml")))


def test_validate_reports_and_exits_1(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((SCENARIOS / "table3_head_on.yaml").read_text().replace("speed_kn: 7.71", "speed_kn: 70"))
    res = run("scenario", "validate", SCENARIOS / "table3_head_on.yaml", bad)
    assert res.exit_code == 1
    assert f"{bad}:" in res.output
    assert "ships[1].speed_kn" in res.output
    assert "maximum" in res.output


def test_show_bad_file_is_a_message_not_a_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    res = run("scenario", "show", bad)
    assert res.exit_code == 1
    assert "invalid YAML" in res.output
    assert "Traceback" not in res.output


def test_plot_writes_png(tmp_path):
    out = tmp_path / "sub" / "p.png"
    res = run("scenario", "plot", SCENARIOS / "table3_head_on.yaml", "-o", out)
    assert res.exit_code == 0, res.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_schema_lists_every_key():
    doc = json.loads(run("scenario", "schema").output)
    assert {"name", "map", "origin", "dt_s", "max_steps", "disturbances", "ships"} <= set(doc["properties"])
    ship = doc["$defs"]["Ship"]["properties"]
    assert {"id", "role", "vessel", "start", "goal", "waypoints", "heading_deg", "speed_kn", "controller"} <= set(ship)


def test_schema_checks_every_shipped_scenario_and_catches_a_misspelt_controller_or_vessel():
    import jsonschema
    import yaml

    doc = json.loads(run("scenario", "schema").output)
    assert doc["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    validator = jsonschema.Draft202012Validator(doc)
    paths = sorted(SCENARIOS.glob("*.yaml"))
    for path in paths:
        assert not list(validator.iter_errors(yaml.safe_load(path.read_text()))), path
    good = yaml.safe_load(paths[0].read_text())
    for key, value in (
        ("controller", "colreg"),
        ("controller", {"name": "colreg"}),
        ("controller", "policy:"),
        ("vessel", "tanker9000"),
    ):
        bad = {**good, "ships": [{**good["ships"][0], key: value}, *good["ships"][1:]]}
        assert list(validator.iter_errors(bad)), (key, value)
    for value in ("colregs", "policy:policies/ppo_gru.pt", {"name": "dwa", "horizon_s": 90}):
        ok = {**good, "ships": [{**good["ships"][0], "controller": value}, *good["ships"][1:]]}
        assert not list(validator.iter_errors(ok)), value
