"""experiments/table7/run.py at a tiny budget: it writes Table 7, Fig. 8 and the convergence report, a call stopped by
SIGTERM or --until goes on where it stopped, a finished stage is never redone; and the convergence criterion on
synthetic curves."""

import importlib.util
import json
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from marine_marl.learning.convergence import settle_point, trailing_mean

SCRIPT = Path(__file__).resolve().parent.parent / "experiments" / "table7" / "run.py"
# 4 waters x 16 steps = 64 steps per PPO iteration, 4 x 4 = 16 per DDPG one: two and eight iterations in 128 steps
RECIPE = """\
budget_steps: 128
waters: {n_envs: 4, ts_counts: [1, 2]}
learner:
  ppo-mlp: {n_steps: 16, hidden: 16, head_sizes: [16], epochs: 1, minibatches: 2, threads: 1}
  ddpg: {n_steps: 4, learning_starts: 32, batch_size: 16, buffer_size: 1000, hidden_sizes: [16],
         updates_per_iteration: 1, threads: 1}
"""


def _command(tmp, *extra):
    return [
        sys.executable,
        str(SCRIPT),
        "--out",
        str(tmp / "out"),
        "--recipe",
        str(tmp / "recipe.yaml"),
        "--seeds",
        "0",
        "--algos",
        "ppo-mlp",
        "ddpg",
        "--classical",
        "vo",
        "--waters",
        "1",
        "--workers",
        "1",
        *extra,
    ]


def _stages(out):
    return json.loads((out / "stages.json").read_text())


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    """A first call stopped by SIGTERM as its first training run starts, then a second call that finishes."""
    tmp = tmp_path_factory.mktemp("table7")
    (tmp / "recipe.yaml").write_text(RECIPE)
    with open(tmp / "first.err", "w") as err:
        first = subprocess.Popen(_command(tmp), stdout=subprocess.PIPE, stderr=err, text=True)
        for line in first.stdout:
            if line.startswith("run  train ppo-mlp s0"):
                first.send_signal(signal.SIGTERM)
        first.wait(timeout=120)
    first_err = (tmp / "first.err").read_text()
    stopped = _stages(tmp / "out")
    second = subprocess.run(_command(tmp), capture_output=True, text=True, timeout=300)
    return tmp / "out", first.returncode, first_err, stopped, second


def test_a_stopped_call_keeps_its_finished_stages(experiment):
    out, status, err, stopped, _ = experiment
    assert status == 143, err
    assert "run the same command again" in err
    assert stopped["bench vo"]["done"] is True
    assert stopped["train ppo-mlp s0"]["done"] is False  # recorded as under way, its key first
    assert "bench ppo-mlp_s0" not in stopped


def test_the_next_call_skips_what_is_done_and_writes_the_outputs(experiment):
    out, _, _, stopped, second = experiment
    assert second.returncode == 0, second.stderr
    lines = [ln for ln in second.stdout.splitlines() if ln.startswith(("run ", "skip "))]
    assert lines == [
        "skip bench vo (done)",
        "run  train ppo-mlp s0",
        "run  bench ppo-mlp_s0",
        "run  train ddpg s0",
        "run  bench ddpg_s0",
    ]
    stages = _stages(out)
    assert stages["bench vo"] == stopped["bench vo"]
    assert all(s["done"] for s in stages.values())
    for name in ("table7.md", "table7.json", "fig8.png", "convergence.md", "convergence.json"):
        assert (out / name).stat().st_size > 0, name
    table = json.loads((out / "table7.json").read_text())
    assert set(table["learned"]) == {"ppo-mlp", "ddpg"} and set(table["classical"]) == {"vo"}
    assert table["learned"]["ddpg"]["mean"].keys() == {"2", "4", "6"}
    assert "| TS number | DDPG | PPO | VO |" in (out / "table7.md").read_text()
    conv = json.loads((out / "convergence.json").read_text())
    assert conv["ppo-mlp"]["iterations"] == 2 and conv["ddpg"]["iterations"] == 8  # the same 128 steps
    assert conv["ppo-mlp"]["mean"]["reason"].startswith("too few iterations")
    assert "not settled" in (out / "convergence.md").read_text()


def test_a_ddpg_run_is_not_begun_in_a_sitting_too_short_to_finish_it(experiment, tmp_path):
    import shutil

    out = tmp_path / "out"
    shutil.copytree(experiment[0], out)
    stages = _stages(out)
    stages["train ddpg s0"]["wall_s"] = 5000.0  # as if seed 0 had taken 5000 s
    (out / "stages.json").write_text(json.dumps(stages))
    (tmp_path / "recipe.yaml").write_text(RECIPE)
    cmd = _command(tmp_path, "--until", "3000")
    cmd[cmd.index("--seeds") + 1 : cmd.index("--seeds") + 2] = ["0", "1"]
    cmd[cmd.index("--algos") + 1 : cmd.index("--algos") + 3] = ["ddpg"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 75, res.stderr
    assert "train ddpg s1 needs one sitting, about 6,000 s" in res.stderr
    assert "train ddpg s1" not in _stages(out)  # nothing begun: the next sitting starts it afresh


def test_a_removed_output_is_made_again_and_nothing_else(experiment):
    out, *_ = experiment
    before = _stages(out)
    ckpts = {p: p.stat().st_mtime_ns for p in (out / "train").glob("*/checkpoint.pt")}
    episodes = {p: p.stat().st_mtime_ns for p in (out / "bench").glob("*/episodes/*.json")}
    (out / "bench" / "ddpg_s0" / "table7.json").unlink()  # as if the call had died before writing it
    again = subprocess.run(_command(out.parent), capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert [ln for ln in again.stdout.splitlines() if ln.startswith("run ")] == ["run  bench ddpg_s0"]
    after = _stages(out)
    assert {k: v for k, v in after.items() if k != "bench ddpg_s0"} == {
        k: v for k, v in before.items() if k != "bench ddpg_s0"
    }
    assert after["bench ddpg_s0"]["calls"] == before["bench ddpg_s0"]["calls"] + 1
    assert {p: p.stat().st_mtime_ns for p in ckpts} == ckpts  # no training run again
    assert {p: p.stat().st_mtime_ns for p in episodes} == episodes  # the benchmark read its episodes back


def test_another_recipe_in_the_same_folder_is_refused(experiment, tmp_path):
    out, *_ = experiment
    (tmp_path / "recipe.yaml").write_text(RECIPE.replace("ts_counts: [1, 2]", "ts_counts: [1, 3]"))
    res = subprocess.run(
        [sys.executable, str(SCRIPT), "--out", str(out), "--recipe", str(tmp_path / "recipe.yaml")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 1
    assert "experiment.json" in res.stderr and "another recipe" in res.stderr


def test_a_bad_recipe_is_named_with_its_key(tmp_path):
    (tmp_path / "recipe.yaml").write_text(RECIPE.replace("epochs: 1", "epochz: 1"))
    res = subprocess.run(_command(tmp_path), capture_output=True, text=True, timeout=120)
    assert res.returncode == 1
    assert f"{tmp_path / 'recipe.yaml'}: learner.ppo-mlp.epochz: unknown setting" in res.stderr


def _script():
    spec = importlib.util.spec_from_file_location("table7_run", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_deadline_stops_a_child_with_one_sigterm_and_waits_for_it(tmp_path):
    run = _script()
    child = textwrap.dedent(f"""
        import signal, sys, time
        def saved(*_):
            open({str(tmp_path / "saved")!r}, "w").write("saved")
            sys.exit(0)
        signal.signal(signal.SIGTERM, saved)
        open({str(tmp_path / "ready")!r}, "w").close()
        time.sleep(60)
    """)
    t0 = time.monotonic()
    with pytest.raises(run.Stop) as stop:
        run.run_child([sys.executable, "-c", child], tmp_path / "log", deadline=time.monotonic() + 3)
    assert stop.value.status == 75
    assert (tmp_path / "saved").read_text() == "saved"  # it was let save, not killed
    assert time.monotonic() - t0 < 30


# ---- the convergence criterion on synthetic curves ----


def _curve(steps_per_iteration, budget, shape, noise=0.0, seed=0):
    x = np.arange(1, budget // steps_per_iteration + 1) * steps_per_iteration
    y = shape(x / budget) + np.random.default_rng(seed).normal(0, noise, len(x))
    return x, trailing_mean(x, y, 0.05 * budget)


def test_a_curve_that_rises_and_levels_off_settles_where_it_levels():
    x, s = _curve(32_768, 10_000_000, lambda f: 1e4 * (1 - np.exp(-f / 0.1)), noise=300)
    r = settle_point(x, s)
    assert r["settled"] and r["reason"] is None
    assert 0.25 < r["env_steps"] / 10_000_000 < 0.45  # within 5 % of the rise from about 3 time constants on
    assert abs(r["plateau"] - 1e4) < 300


def test_a_curve_still_rising_at_the_end_has_not_settled():
    x, s = _curve(32_768, 10_000_000, lambda f: 1e4 * f, noise=300)
    r = settle_point(x, s)
    assert not r["settled"] and r["index"] is None and r["reason"] == "still moving"


def test_a_curve_that_swings_to_the_end_has_not_settled():
    x, s = _curve(1_024, 10_000_000, lambda f: 1e4 * (1 - np.exp(-f / 0.1)) + 3e3 * np.sin(2 * np.pi * f / 0.3))
    assert not settle_point(x, s)["settled"]


def test_one_curve_settles_at_the_same_step_whatever_the_size_of_an_iteration():
    def shape(f):
        return 1e4 * (1 - np.exp(-f / 0.1))

    ppo, ddpg = (settle_point(*_curve(n, 10_000_000, shape)) for n in (32_768, 1_024))
    assert abs(ppo["env_steps"] - ddpg["env_steps"]) < 2 * 32_768


def test_too_few_iterations_are_no_judgement():
    x, s = _curve(32_768, 32_768 * 5, lambda f: f)
    assert settle_point(x, s)["reason"] == "too few iterations (5 < 10 since the first episode ended)"


def test_the_trailing_mean_skips_iterations_without_an_ended_episode():
    x = np.array([1, 2, 3, 4, 5, 6]) * 10
    y = np.array([np.nan, 2.0, np.nan, 4.0, 6.0, np.nan])
    np.testing.assert_equal(trailing_mean(x, y, 20), [np.nan, 2.0, 2.0, 4.0, 5.0, 6.0])


def test_the_criterion_starts_at_the_first_ended_episode():
    x, s = _curve(32_768, 10_000_000, lambda f: 1e4 * (1 - np.exp(-f / 0.1)))
    s[:20] = np.nan  # no episode ended in the first 20 iterations
    r = settle_point(x, s)
    assert r["settled"] and r["index"] > 20 and r["env_steps"] == x[r["index"]]  # an index into the whole run
