"""The benchmark: Table 7's layout from the episodes it ran, and resuming without rerunning finished work."""

import json
from pathlib import Path

import pytest
import torch
from click.testing import CliRunner

from marine_marl.cli import main
from marine_marl.evaluation import benchmark as bm

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
SET = [SCENARIOS / f"table3_{n}.yaml" for n in ("head_on", "crossing_give_way", "overtaking")]


def test_table_counts_what_it_ran(tmp_path):
    records = bm.run_benchmark(SET, ["apf", "dwa"], tmp_path, workers=1)
    assert len(records) == 6
    assert {r["algo"] for r in records} == {"apf", "dwa"}
    table = bm.summarise(records)
    for algo in ("apf", "dwa"):
        row = table[algo][1]
        assert row["episodes"] == 3
        assert row["successes"] == sum(r["outcome"] == "goal" for r in records if r["algo"] == algo)
    md = bm.table7_markdown(table)
    assert md.splitlines()[0] == "| TS number | APF | DWA |"
    assert md.splitlines()[2].startswith(f"| 1 | {table['apf'][1]['successes']}/")


def test_colregs_compliance_is_the_share_of_the_own_ships_judged_encounters_that_kept_every_rule(tmp_path):
    records = [
        {"algo": "vo", "n_ts": 2, "outcome": "goal", "time_s": 900.0, "min_cpa_nm": 0.5, "ts_pass_through": True}
        | {"encounters_judged": judged, "encounters_compliant": kept, "step_compliance": steps}
        for judged, kept, steps in ((3, 3, 0.9), (1, 0, 0.2), (0, 0, None))
    ]
    row = bm.summarise(records)["vo"][2]
    assert row["colregs_compliance"] == 3 / 4  # pooled over the encounters, not the mean of 1.0 and 0.0
    assert row["encounters_judged"] == 4
    assert row["step_compliance"] == pytest.approx(0.55)  # the env's per-step figure, kept beside it
    assert "| 0.75 (4) | 0.55 |" in bm.table7_markdown({"vo": {2: row}})
    (ran,) = bm.run_benchmark(SET[:1], ["apf"], tmp_path, workers=1)
    assert ran["encounters_judged"] == 1  # the head-on TS, from the own ship's side only
    assert ran["encounters_compliant"] in (0, 1)


def test_resume_skips_finished_jobs(tmp_path, monkeypatch):
    bm.run_benchmark(SET[:1], ["apf"], tmp_path, workers=1)
    monkeypatch.setattr(bm, "ProcessPoolExecutor", None)  # any rerun of a job would need the pool
    again = bm.run_benchmark(SET[:1], ["apf"], tmp_path, workers=1)
    assert len(again) == 1
    assert again[0]["algo"] == "apf"


def test_a_resumed_run_keeps_the_order_of_the_algorithms(tmp_path):
    bm.run_benchmark(SET[:1], ["dwa"], tmp_path, workers=1)  # the second algorithm finished first
    records = bm.run_benchmark(SET[:1], ["apf", "dwa"], tmp_path, workers=1)
    assert [r["algo"] for r in records] == ["apf", "dwa"]
    assert bm.table7_markdown(bm.summarise(records)).splitlines()[0] == "| TS number | APF | DWA |"


def test_benchmark_command_writes_table_and_figure(tmp_path):
    folder = tmp_path / "set"
    folder.mkdir()
    for p in SET[:2]:
        (folder / p.name).write_text(p.read_text())
    out = tmp_path / "out"
    res = CliRunner().invoke(
        main, ["benchmark", "--algos", "apf", "--set", str(folder), "--workers", "1", "--out", str(out)]
    )
    assert res.exit_code == 0, res.output
    assert "| TS number | APF |" in (out / "table7.md").read_text()
    assert json.loads((out / "table7.json").read_text())["apf"]["1"]["episodes"] == 2
    assert (out / "fig13.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "table7.csv").is_file()


def test_a_results_folder_keeps_one_environment_config(tmp_path):
    from marine_marl.env.config import EnvConfig
    from marine_marl.errors import InputError

    bm.run_benchmark(SET[:1], ["apf"], tmp_path, workers=1, config=EnvConfig(speed_authority="action_area"))
    assert json.loads((tmp_path / "env.json").read_text())["speed_authority"] == "action_area"
    try:
        bm.run_benchmark(SET[:1], ["dwa"], tmp_path, workers=1)  # the defaults: another config
    except InputError as e:
        assert e.file == str(tmp_path / "env.json")
        assert "another environment config" in e.problem
    else:
        raise AssertionError("episodes of two configs mixed in one folder")


def test_the_ts_reading_is_the_scenarios_unless_overridden_and_each_table_says_which(tmp_path):
    from marine_marl.errors import InputError

    ghost = tmp_path / "ghost.yaml"
    ghost.write_text(SET[0].read_text().replace("\nships:", "\nts_pass_through: true\nships:"))
    records = bm.run_benchmark([ghost], ["apf"], tmp_path / "as_written", workers=1)
    assert records[0]["ts_pass_through"] is True
    assert "pass through each other" in bm.table7_markdown(bm.summarise(records))
    records = bm.run_benchmark([ghost], ["apf"], tmp_path / "collide", workers=1, ts_pass_through=False)
    assert records[0]["ts_pass_through"] is False
    assert "collide with each other" in bm.table7_markdown(bm.summarise(records))
    try:
        bm.run_benchmark([ghost], ["dwa"], tmp_path / "collide", workers=1)  # the other reading, same folder
    except InputError as e:
        assert e.file == str(tmp_path / "collide" / "scenarios.json")
    else:
        raise AssertionError("episodes of two readings mixed in one folder")


@pytest.mark.parametrize("chosen, want", [(None, 1), ("2", 2)])
def test_a_worker_runs_one_torch_thread_unless_the_caller_chose(monkeypatch, chosen, want):
    if chosen is None:
        monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    else:
        monkeypatch.setenv("OMP_NUM_THREADS", chosen)
    with bm._pool(1) as pool:
        assert pool.submit(torch.get_num_threads).result() == want
