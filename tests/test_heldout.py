"""Held-out evaluation in generated waters."""

from click.testing import CliRunner

from marine_marl.cli import main
from marine_marl.evaluation.heldout import evaluate_heldout, heldout_scenarios


def test_every_episode_is_counted_once():
    res = evaluate_heldout({"os": "colregs"}, n_waters=3, ts_counts=(2, 4))
    assert set(res) == {2, 4}
    for r in res.values():
        assert r["goal"] + r["collision"] + r["grounding"] + r["timeout"] == r["episodes"] == 3
        assert r["success_rate"] == r["goal"] / 3


def test_training_waters_can_be_evaluated_for_comparison():
    held, train = (heldout_scenarios(2, 2, seed0=5, purpose=p) for p in ("eval", "train"))
    assert [s.name for s in held] == ["gen_eval_5_ts2", "gen_eval_6_ts2"]
    assert [s.name for s in train] == ["gen_train_5_ts2", "gen_train_6_ts2"]
    assert held[0].ships[0].start != train[0].ships[0].start  # other waters, not other names
    res = CliRunner().invoke(
        main, ["evaluate", "--agent", "os=constant", "--waters", "1", "--ts", "2", "--purpose", "train"]
    )
    assert res.exit_code == 0, res.output
    assert res.output.startswith("2 TSs: success "), res.output


def test_evaluate_command():
    res = CliRunner().invoke(main, ["evaluate", "--agent", "os=constant", "--waters", "2", "--ts", "2"])
    assert res.exit_code == 0, res.output
    assert res.output.startswith("2 TSs: success ")
    bad = CliRunner().invoke(main, ["evaluate", "--agent", "ts1=colregs", "--waters", "2"])
    assert bad.exit_code == 1
    assert "unknown role 'ts1'; roles are all, os, ts" in bad.output


def test_closest_approach_counts_only_ships_still_sailing():
    from marine_marl.evaluation.batch import run_batch
    from marine_marl.scenario import load_scenario_text

    # the TS ahead reaches its goal at 180 s and leaves the scenario; the OS would have overtaken its ghost at 900 s
    sc = load_scenario_text("""name: ghost
ships:
  - {id: os, role: own, start: [0, 0], goal: [0, 3], speed_kn: 10, controller: constant}
  - {id: ts1, role: target, start: [0, 1.0], goal: [0, 1.3], speed_kn: 6, controller: constant}
""")
    rec = run_batch([sc], {"os": "constant"})[0]
    assert rec["outcome"] == "goal"
    assert rec["min_cpa_nm"] > 0.136
