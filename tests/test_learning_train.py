"""train(): logs, checkpoint, resume continuing the iteration count and optimizer state, determinism per seed, and
errors for bad settings."""

import csv

import pytest
import torch

from marine_marl.errors import InputError
from marine_marl.learning.checkpoint import load_checkpoint
from marine_marl.learning.train import train
from marine_marl.learning.vec_env import PointGoalVecEnv

TINY = {"n_steps": 8, "minibatches": 2, "epochs": 2, "hidden": 16, "threads": 1}  # 4 envs x 8 = 32 steps/iteration


def _env():
    return PointGoalVecEnv(4, max_steps=10)


def _rows(out):
    with open(out / "progress.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_train_writes_logs_and_a_checkpoint(tmp_path):
    result = train("ppo-gru", _env, steps=64, seed=0, out_dir=tmp_path, config=TINY, progress=False)
    assert result["iteration"] == 2
    assert result["env_steps"] == 64
    rows = _rows(tmp_path)
    assert [r["iteration"] for r in rows] == ["1", "2"]
    assert [r["env_steps"] for r in rows] == ["32", "64"]
    assert {
        "episode_reward_mean",
        "success_rate",
        "collision_rate",
        "policy_loss",
        "value_loss",
        "entropy",
        "approx_kl",
        "steps_per_s",
    } <= set(rows[0])
    assert any((tmp_path / "tb").iterdir())
    ck = load_checkpoint(tmp_path / "checkpoint.pt")
    assert ck["algo"] == "ppo-gru"
    assert ck["config"]["torso"] == "gru"
    assert ck["config"]["hidden"] == 16
    assert ck["layout"].name == "point_goal.v1+0"
    assert ck["layout"].obs_dim == 4


def test_resume_continues_the_iteration_count(tmp_path):
    train("ppo-lstm", _env, steps=64, seed=0, out_dir=tmp_path, config=TINY, progress=False, save_every=1)
    with open(tmp_path / "progress.csv", "a") as f:  # a row logged after the last save, before a crash
        f.write("3," + ",".join(["0"] * (len(_rows(tmp_path)[0]) - 1)) + "\n")
    result = train("ppo-lstm", _env, steps=128, seed=0, out_dir=tmp_path, config=TINY, resume=True, progress=False)
    assert result["iteration"] == 4
    assert result["env_steps"] == 128
    rows = _rows(tmp_path)
    assert [r["iteration"] for r in rows] == ["1", "2", "3", "4"]
    assert rows[2]["env_steps"] == "96"
    adam = load_checkpoint(tmp_path / "checkpoint.pt")["train_state"]["optimizer"]["state"][0]
    assert int(adam["step"]) == 4 * TINY["epochs"] * TINY["minibatches"]  # the optimizer went on, too


def test_a_resumed_leg_may_anneal_the_learning_rate(tmp_path):
    train("ppo-gru", _env, steps=64, seed=0, out_dir=tmp_path, config={**TINY, "threads": 2}, progress=False)
    old = [{k: v for k, v in r.items() if k != "learning_rate"} for r in _rows(tmp_path)]
    with open(tmp_path / "progress.csv", "w", newline="") as f:  # a log from before the column existed
        writer = csv.DictWriter(f, fieldnames=list(old[0]))
        writer.writeheader()
        writer.writerows(old)
    # a lower rate, constant to 96 steps, then to 0 at 160, and a longer discount horizon
    anneal = {**TINY, "learning_rate": 1e-4, "lr_anneal_steps": [96, 160], "bound_coef": 1.0, "gamma": 0.99}
    anneal["threads"] = 1  # and on one thread: how fast, not what
    train("ppo-gru", _env, steps=160, seed=0, out_dir=tmp_path, config=anneal, resume=True, progress=False)
    rows = _rows(tmp_path)
    assert [{k: v for k, v in r.items() if k != "learning_rate"} for r in rows[:2]] == old
    assert [r["learning_rate"] for r in rows[:2]] == ["", ""]  # the header widened, the old rows kept
    lrs = [float(r["learning_rate"]) for r in rows[2:]]
    assert lrs == pytest.approx([1e-4, 1e-4 * (1 - 32 / 64), 0.0])  # the updates after steps 96, 128, 160
    ck = load_checkpoint(tmp_path / "checkpoint.pt")
    assert ck["config"]["lr_anneal_steps"] == (96, 160)
    assert ck["config"]["bound_coef"] == 1.0
    assert ck["config"]["learning_rate"] == 1e-4
    assert ck["config"]["gamma"] == 0.99
    assert ck["config"]["epochs"] == TINY["epochs"]
    assert ck["train_state"]["optimizer"]["param_groups"][0]["lr"] == 0.0
    with pytest.raises(InputError, match="0 <= from < to") as e:
        train("ppo-gru", _env, steps=32, out_dir=tmp_path / "bad", config={"lr_anneal_steps": [64, 64]}, progress=False)
    assert e.value.key == "lr_anneal_steps"


def test_same_seed_same_run(tmp_path):
    runs = []
    for name in ("a", "b", "c"):
        seed = 1 if name == "c" else 0
        train("ppo-gru", _env, steps=64, seed=seed, out_dir=tmp_path / name, config=TINY, progress=False)
        runs.append([{k: v for k, v in r.items() if k != "steps_per_s"} for r in _rows(tmp_path / name)])
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]
    w = [load_checkpoint(tmp_path / n / "checkpoint.pt")["weights"] for n in "ab"]
    assert all(torch.equal(w[0][k], w[1][k]) for k in w[0])


def test_ddpg_trains_and_resumes(tmp_path):
    cfg = {
        "learning_starts": 32,
        "buffer_size": 1000,
        "batch_size": 16,
        "n_steps": 4,
        "updates_per_iteration": 4,
        "hidden_sizes": [32, 32],
        "threads": 1,
    }
    train("ddpg", _env, steps=64, seed=0, out_dir=tmp_path, config=cfg, progress=False)
    result = train("ddpg", _env, steps=96, seed=0, out_dir=tmp_path, config=cfg, resume=True, progress=False)
    rows = _rows(tmp_path)
    assert result["iteration"] == 6
    assert [r["iteration"] for r in rows] == [str(i) for i in range(1, 7)]
    # Learning starts after 32 steps; on resume once the emptied buffer holds a batch again.
    assert rows[0]["critic_loss"] == "nan"
    assert float(rows[-1]["critic_loss"]) >= 0


def test_bad_settings_are_reported(tmp_path):
    with pytest.raises(InputError, match="unknown algorithm 'ppo-rnn'"):
        train("ppo-rnn", _env, steps=32, out_dir=tmp_path, progress=False)
    with pytest.raises(InputError, match="unknown setting 'lr'; known: torso, "):
        train("ppo-gru", _env, steps=32, out_dir=tmp_path, config={"lr": 1e-3}, progress=False)
    with pytest.raises(InputError, match="ppo-gru has a gru torso, not 'lstm'"):
        train("ppo-gru", _env, steps=32, out_dir=tmp_path, config={"torso": "lstm"}, progress=False)
    with pytest.raises(InputError, match="checkpoint not found"):
        train("ppo-gru", _env, steps=32, out_dir=tmp_path / "none", resume=True, progress=False)
    train("ppo-mlp", _env, steps=32, out_dir=tmp_path, config=TINY, progress=False)
    with pytest.raises(InputError, match="trained with ppo-mlp, not ppo-gru"):
        train("ppo-gru", _env, steps=64, out_dir=tmp_path, config=TINY, resume=True, progress=False)
    with pytest.raises(InputError, match="these settings differ: epochs"):
        train("ppo-mlp", _env, steps=64, out_dir=tmp_path, config={**TINY, "epochs": 3}, resume=True, progress=False)
    saved = torch.load(tmp_path / "checkpoint.pt", weights_only=False)  # as written by another version
    torch.save({**saved, "config": {**saved["config"], "burn_in": 8}}, tmp_path / "checkpoint.pt")
    with pytest.raises(InputError, match="unknown setting 'burn_in'") as e:
        train("ppo-mlp", _env, steps=64, out_dir=tmp_path, config=TINY, resume=True, progress=False)
    assert e.value.file == str(tmp_path / "checkpoint.pt")
    assert e.value.key == "config.burn_in"


def test_steps_between_whole_iterations_are_rounded_up_and_said(tmp_path, capsys):
    per_iteration = TINY["n_steps"] * 4  # PointGoalVecEnv(4)
    result = train("ppo-mlp", _env, steps=per_iteration + 1, seed=0, out_dir=tmp_path, config=TINY)
    assert result["env_steps"] == 2 * per_iteration
    err = capsys.readouterr().err
    assert "ppo-mlp: setting up the training environments" in err
    assert f"{per_iteration + 1:,} steps run to {2 * per_iteration:,}" in err
