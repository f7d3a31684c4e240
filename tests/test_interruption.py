"""Nothing lost to an interruption: training saves by wall time and on SIGTERM/SIGINT and resumes from there; a
benchmark redoes an unreadable job file and takes its workers down with it; ``run --out`` checks its folder first,
writes each record atomically and says what it overwrote."""

import csv
import errno
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from click.testing import CliRunner

from marine_marl.cli import main
from marine_marl.errors import InputError
from marine_marl.evaluation import benchmark as bm
from marine_marl.evaluation import records, runner
from marine_marl.evaluation.runner import run_episode
from marine_marl.learning import train as train_module
from marine_marl.learning.checkpoint import load_checkpoint
from marine_marl.learning.train import train
from marine_marl.learning.vec_env import PointGoalVecEnv
from marine_marl.scenario import load_scenario

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
SET = [SCENARIOS / f"table3_{n}.yaml" for n in ("head_on", "crossing_give_way", "overtaking")]
TINY = {"n_steps": 8, "minibatches": 2, "epochs": 2, "hidden": 16, "threads": 1}  # 4 envs x 8 = 32 steps/iteration


def _env():
    return PointGoalVecEnv(4, max_steps=10)


class _SignalledEnv(PointGoalVecEnv):
    """Sends the process ``signum`` at its ``at``-th step, in the middle of an iteration."""

    def __init__(self, signum, at):
        super().__init__(4, max_steps=10)
        self.signum, self.at, self.n = signum, at, 0

    def step(self, actions):
        self.n += 1
        if self.n == self.at:
            signal.raise_signal(self.signum)
        return super().step(actions)


def _rows(out):
    with open(out / "progress.csv", newline="") as f:
        return [{k: v for k, v in r.items() if k != "steps_per_s"} for r in csv.DictReader(f)]


def test_a_short_wall_time_interval_saves_mid_run(tmp_path, monkeypatch):
    saved = []
    save = train_module.save_checkpoint
    monkeypatch.setattr(
        train_module, "save_checkpoint", lambda *a, **k: (saved.append(a[5]["iteration"]), save(*a, **k))
    )
    train("ppo-gru", _env, steps=96, out_dir=tmp_path / "a", config=TINY, progress=False)
    assert saved == [3]  # by default only at the end
    train("ppo-gru", _env, steps=96, out_dir=tmp_path / "b", config=TINY, progress=False, save_every_s=0.0)
    assert saved == [3, 1, 2, 3]
    assert _rows(tmp_path / "a") == _rows(tmp_path / "b")  # saving changes nothing the run computes


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_saves_after_the_iteration_and_resume_continues_exactly(tmp_path, signum, capfd):
    before = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGINT)}
    # 8 steps an iteration: the 12th is in the second
    res = train(
        "ppo-lstm", lambda: _SignalledEnv(signum, 12), 10**6, out_dir=tmp_path / "a", config=TINY, progress=False
    )
    assert res["stopped_by"] == signum.name
    assert res["iteration"] == 2
    assert f"{signum.name}: stopped after iteration 2 (64 env steps)" in capfd.readouterr().err
    assert {s: signal.getsignal(s) for s in before} == before
    assert load_checkpoint(tmp_path / "a" / "checkpoint.pt")["train_state"]["iteration"] == 2
    # the same as resuming from the checkpoint of a run that went to 64 steps
    train("ppo-lstm", _env, steps=64, out_dir=tmp_path / "b", config=TINY, progress=False)
    for run in "ab":
        train("ppo-lstm", _env, steps=128, out_dir=tmp_path / run, config=TINY, resume=True, progress=False)
    assert [r["iteration"] for r in _rows(tmp_path / "a")] == ["1", "2", "3", "4"]
    assert _rows(tmp_path / "a") == _rows(tmp_path / "b")
    w = [load_checkpoint(tmp_path / run / "checkpoint.pt")["weights"] for run in "ab"]
    assert all(torch.equal(w[0][k], w[1][k]) for k in w[0])


def test_the_train_command_stopped_by_a_signal_exits_as_stopped(tmp_path):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text("waters:\n  n_envs: 2\n  ts_counts: [1]\nlearner:\n  n_steps: 8\n  minibatches: 2\n  threads: 1\n")
    cmd = [sys.executable, "-c", "from marine_marl.cli import main; main()", "train", "--algo", "ppo-mlp"]
    cmd += ["--config", str(cfg)]
    proc = subprocess.Popen([*cmd, "--steps", "1000000000", "--out", str(tmp_path / "run")], stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while not (tmp_path / "run" / "progress.csv").is_file() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 128 + signal.SIGTERM, err.decode()  # saved, but not done: a script must not go on
    assert (tmp_path / "run" / "checkpoint.pt").is_file()


def test_sigterm_from_outside_leaves_a_checkpoint_to_resume(tmp_path):
    code = (
        "import sys; from marine_marl.learning.train import train; from marine_marl.learning.vec_env import "
        f"PointGoalVecEnv; train('ppo-mlp', lambda: PointGoalVecEnv(4, max_steps=10), 10**9, out_dir=sys.argv[1], "
        f"config={TINY!r}, progress=False)"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, str(tmp_path)], stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while not (tmp_path / "progress.csv").is_file() and time.monotonic() < deadline:
            time.sleep(0.1)  # a row is logged: the handlers are in place
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, err.decode()
    assert "SIGTERM: stopped after iteration" in err.decode()
    done = load_checkpoint(tmp_path / "checkpoint.pt")["train_state"]["iteration"]
    assert len(_rows(tmp_path)) == done
    res = train("ppo-mlp", _env, (done + 1) * 32, out_dir=tmp_path, config=TINY, resume=True, progress=False)
    assert res["iteration"] == done + 1
    assert [r["iteration"] for r in _rows(tmp_path)] == [str(i) for i in range(1, done + 2)]


def test_a_cut_short_job_file_is_run_again(tmp_path, recwarn):
    whole = bm.run_benchmark(SET[:2], ["apf"], tmp_path, workers=1, chunk=1)
    job = tmp_path / "episodes" / "apf_ts1_001.json"
    text = job.read_text()
    job.write_text(text[: len(text) // 2])
    again = bm.run_benchmark(SET[:2], ["apf"], tmp_path, workers=1, chunk=1)
    assert again == whole
    assert job.read_text() == text
    assert [str(w.message) for w in recwarn] == [f"{job} is unreadable (cut short?): running its scenarios again"]


@pytest.mark.parametrize("interrupt", ["KeyboardInterrupt", "SIGTERM"])
def test_an_interrupt_terminates_the_workers(tmp_path, monkeypatch, interrupt):
    workers = []

    class Pool(bm.ProcessPoolExecutor):
        def shutdown(self, *args, **kwargs):
            workers.extend((self._processes or {}).values())
            super().shutdown(*args, **kwargs)

    def progress(n):  # after the first job, while the second runs
        if interrupt == "SIGTERM":
            signal.raise_signal(signal.SIGTERM)
        raise KeyboardInterrupt

    monkeypatch.setattr(bm, "ProcessPoolExecutor", Pool)
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(KeyboardInterrupt):
        bm.run_benchmark(SET, ["apf"], tmp_path, workers=1, chunk=1, progress=progress)
    for p in workers:
        p.join(60)  # a worker left to finish its job would exit 0, not by SIGTERM
    assert [p.exitcode for p in workers] == [-signal.SIGTERM]  # terminated in the second job, not waited for
    assert signal.getsignal(signal.SIGTERM) is before
    assert sorted(p.name for p in (tmp_path / "episodes").iterdir()) == ["apf_ts1_000.json"]


def test_an_interrupted_benchmark_command_says_what_is_kept(tmp_path, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(bm, "run_benchmark", interrupted)
    res = CliRunner().invoke(main, ["benchmark", "--algos", "apf", "--set", str(SCENARIOS), "--out", str(tmp_path)])
    assert res.exit_code == 130
    assert f"interrupted: the finished jobs are kept in {tmp_path}/episodes; run again to go on" in res.output


@pytest.fixture(scope="module")
def episode():
    return run_episode(load_scenario(SCENARIOS / "table3_head_on.yaml"), {}, seed=0)


def test_run_checks_its_folder_before_simulating(tmp_path, monkeypatch):
    (tmp_path / "file.txt").write_text("")
    out = tmp_path / "file.txt" / "out"  # under a regular file: no one can write there, root included

    def unexpected(*args, **kwargs):
        raise AssertionError("simulated before the folder was checked")

    monkeypatch.setattr(runner, "run_episode", unexpected)
    res = CliRunner().invoke(main, ["run", str(SCENARIOS / "table3_head_on.yaml"), "--out", str(out)])
    assert res.exit_code == 1, res.output
    assert f"error: {out}: cannot write the records there: Not a directory" in res.output
    with pytest.raises(InputError, match="cannot write the records there") as e:
        records.prepare_out_dir(out)
    assert e.value.file == str(out)


def test_run_says_what_it_overwrote(tmp_path):
    (tmp_path / "metrics.json").write_text("{}")
    (tmp_path / "episode.png").write_text("")
    res = CliRunner().invoke(main, ["run", str(SCENARIOS / "table3_head_on.yaml"), "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert f"overwrote {tmp_path / 'metrics.json'}, {tmp_path / 'episode.png'}" in res.output
    assert json.loads((tmp_path / "metrics.json").read_text())["ships"]


def test_a_record_cut_short_keeps_the_previous_file(tmp_path, monkeypatch, episode):
    records.write_episode(episode, tmp_path)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}

    def disk_full(ep, path):
        Path(path).write_text("t,ship,x\n0,os,")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(records, "write_trajectory_csv", disk_full)
    with pytest.raises(OSError, match="No space left"):
        records.write_episode(episode, tmp_path)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before  # the same files, no temporary one left
    res = CliRunner().invoke(main, ["run", str(SCENARIOS / "table3_head_on.yaml"), "--out", str(tmp_path)])
    assert res.exit_code == 1
    assert f"error: {tmp_path}: cannot write the records: No space left on device" in res.output
    assert (tmp_path / "trajectory.csv").read_bytes() == before["trajectory.csv"]
