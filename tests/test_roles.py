"""Controllers by role in evaluation (``--agents ROLE=CONTROLLER``): which ships each role reaches, episodes that run
until every ship has ended, and every ship's figures in the records and tables."""

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from marine_marl.cli import main
from marine_marl.errors import InputError
from marine_marl.evaluation import benchmark as bm
from marine_marl.evaluation.batch import fleet_figures, run_batch
from marine_marl.scenario import load_scenario, load_scenario_text

REPO = Path(__file__).resolve().parent.parent
POLICY = f"policy:{REPO / 'policies/ppo_gru.pt'}"

# Two TSs on reciprocal tracks, 2 nm apart, meet each other head-on at (1, 0) at 720 s; the own ship passes 4 nm
# east of them, well clear.
CROSSING = """name: two_ts
ts_pass_through: {ghost}
ships:
  - {{id: os, role: own, start: [5.0, -1.0], goal: [5.0, 2.5], speed_kn: 14, controller: constant}}
  - {{id: ts1, role: target, start: [0.0, 0.0], goal: [3.0, 0.0], speed_kn: 5, controller: constant}}
  - {{id: ts2, role: target, start: [2.0, 0.0], goal: [-1.0, 0.0], speed_kn: 5, controller: constant}}
"""


def _crossing(ghost: bool):
    return load_scenario_text(CROSSING.format(ghost=str(ghost).lower()))


def test_each_role_reaches_its_ships_and_os_and_ts_stand_over_all():
    sc = _crossing(True)
    names = {s.id: s.controller for s in sc.with_roles({"all": "colregs", "ts": "dwa"}).ships}
    assert names == {"os": "colregs", "ts1": "dwa", "ts2": "dwa"}
    names = {s.id: s.controller for s in sc.with_roles({"all": "apf", "os": "vo"}).ships}
    assert names == {"os": "vo", "ts1": "apf", "ts2": "apf"}
    assert {s.controller for s in sc.with_roles({}).ships} == {"constant"}
    with pytest.raises(InputError, match="unknown role"):
        sc.with_roles({"ts1": "colregs"})  # a ship's id is `run --agent`'s, not a role
    with pytest.raises(InputError, match="unknown controller"):
        sc.with_roles({"ts": "colreg"})


def test_with_the_tss_given_the_episode_runs_until_every_ship_has_ended():
    sc = _crossing(True)
    (own_episode,) = run_batch([sc], {"os": "constant"})
    (every_ship,) = run_batch([sc], {"os": "constant", "ts": "constant"})
    assert own_episode["episode_end"] == "own"
    assert every_ship["episode_end"] == "all"
    for rec in (own_episode, every_ship):  # the own ship's figures do not depend on how long the others sail on
        assert rec["outcome"] == "goal"
        assert [s["id"] for s in rec["ships"]] == ["os", "ts1", "ts2"]
    assert own_episode["time_s"] == every_ship["time_s"]
    os_time = own_episode["time_s"]
    assert [s["outcome"] for s in own_episode["ships"][1:]] == ["running", "running"]  # stopped with her
    assert [s["outcome"] for s in every_ship["ships"][1:]] == ["goal", "goal"]  # 3 nm at 5 kn: 2,160 s
    assert all(s["time_s"] > os_time for s in every_ship["ships"][1:])


def test_scripted_tss_that_pass_through_each_other_have_no_encounter_and_others_do():
    ghosts, real = (run_batch([_crossing(g)], {"os": "constant", "ts": "constant"})[0] for g in (True, False))
    by_id = {s["id"]: s for s in ghosts["ships"]}
    assert by_id["ts1"]["outcome"] == by_id["ts2"]["outcome"] == "goal"
    assert by_id["ts1"]["encounters_judged"] == by_id["ts2"]["encounters_judged"] == 0
    by_id = {s["id"]: s for s in real["ships"]}
    assert by_id["ts1"]["outcome"] == by_id["ts2"]["outcome"] == "collision"  # constant courses, head-on
    assert by_id["ts1"]["encounters_judged"] == by_id["ts2"]["encounters_judged"] == 1
    assert by_id["ts1"]["encounters_compliant"] == 0  # a collision is never compliant
    assert fleet_figures([real])["ship_collisions"] == 2
    assert fleet_figures([real])["fleet_success_rate"] == 0.0


def test_learned_tss_are_on_no_fixed_track_so_their_meeting_is_judged():
    sc = _crossing(True)
    (rec,) = run_batch([sc], {"os": "constant", "ts": POLICY})
    assert {s["controller"] for s in rec["ships"][1:]} == {POLICY}
    assert all(s["outcome"] != "running" for s in rec["ships"])
    assert rec["ships"][1]["encounters_judged"] >= 1  # learned ships see each other: their encounter is judged


def _ship(role, outcome, judged=0, kept=0):
    return {"role": role, "outcome": outcome, "encounters_judged": judged, "encounters_compliant": kept}


def test_fleet_figures_pool_every_ships_encounters_and_need_whole_episodes():
    recs = [
        {"episode_end": "all", "ships": [_ship("own", "goal", 2, 2), _ship("target", "goal", 2, 1)]},
        {"episode_end": "all", "ships": [_ship("own", "goal", 1, 0), _ship("target", "collision", 1, 0)]},
    ]
    f = fleet_figures(recs)
    assert f["fleet_success_rate"] == 0.5
    assert f["ship_collisions"] == 1
    assert f["ts_colregs_compliance"] == 1 / 3 and f["ts_encounters_judged"] == 3
    assert f["fleet_colregs_compliance"] == 3 / 6 and f["fleet_encounters_judged"] == 6
    assert fleet_figures([{**recs[0], "episode_end": "own"}, recs[1]])["fleet_success_rate"] is None
    assert fleet_figures([{"outcome": "goal"}]) == {}  # records from before every ship was recorded


def test_benchmark_runs_the_tss_by_role_and_reports_every_ship(tmp_path):
    paths = [REPO / "scenarios/benchmark/b01_s2751_w05705_ts2.yaml"]
    records = bm.run_benchmark(paths, ["apf"], tmp_path / "a", workers=1, agents={"ts": "colregs"})
    (rec,) = records
    assert [s["controller"] for s in rec["ships"]] == ["apf", "colregs", "colregs"]
    assert rec["episode_end"] == "all"
    row = bm.summarise(records)["apf"][2]
    assert row["fleet_success_rate"] == float(all(s["outcome"] == "goal" for s in rec["ships"]))
    assert row["ts_encounters_judged"] == sum(s["encounters_judged"] for s in rec["ships"][1:])
    md = bm.table7_markdown(bm.summarise(records))
    assert "| APF | 2 | " + f"{row['fleet_success_rate']:.2f} |" in md
    with pytest.raises(InputError):  # the same folder under other TS controllers
        bm.run_benchmark(paths, ["apf"], tmp_path / "a", workers=1, agents={"ts": "vo"})
    assert json.loads((tmp_path / "a" / "scenarios.json").read_text())["agents"] == {"ts": "colregs"}


def test_benchmark_and_evaluate_commands_take_roles(tmp_path):
    run = CliRunner().invoke
    res = run(main, ["benchmark", "--agents", "all=colregs", "--algos", "apf", "--out", str(tmp_path / "x")])
    assert res.exit_code == 1 and "leave out --algos" in res.output
    res = run(main, ["benchmark", "--agents", "tss=colregs", "--out", str(tmp_path / "x")])
    assert res.exit_code == 1 and "unknown role 'tss'" in res.output
    res = run(main, ["evaluate", "--agents", "ts=policy:nowhere.pt", "--waters", "1"])
    assert res.exit_code == 1 and "--agents ts" in res.output and "not found" in res.output
    res = run(main, ["evaluate", "--agents", "all=colregs", "--waters", "2", "--ts", "2"])
    assert res.exit_code == 0, res.output
    assert "every ship at goal" in res.output
    set_dir = tmp_path / "set"
    set_dir.mkdir()
    src = REPO / "scenarios/benchmark/b01_s2751_w05705_ts2.yaml"
    text = src.read_text().replace("../../maps/", f"{REPO / 'maps'}/")
    (set_dir / src.name).write_text(text)
    assert load_scenario(set_dir / src.name).name == "b01_s2751_w05705_ts2"
    out = tmp_path / "fleet"
    args = ["benchmark", "--set", str(set_dir), "--agents", "all=colregs", "--workers", "1", "--out", str(out)]
    res = run(main, args)
    assert res.exit_code == 0, res.output
    table = json.loads((out / "table7.json").read_text())
    assert list(table) == ["agents"]
    assert table["agents"]["2"]["fleet_success_rate"] is not None
