"""Checkpoints: save -> load -> the same actions (state carried, reset per env), clear errors for a checkpoint that does
not fit the environment or is not a checkpoint, atomic writes."""

import struct
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from marine_marl.errors import InputError
from marine_marl.layout import Layout
from marine_marl.learning.checkpoint import Policy, load_checkpoint, save_checkpoint, weights_hash
from marine_marl.learning.ddpg import DDPG, DDPGConfig
from marine_marl.learning.ppo import PPO, ActorCritic, PPOConfig
from marine_marl.learning.vec_env import PointGoalVecEnv


def _trained(algo, env):
    if algo == "ddpg":
        learner = DDPG(
            env,
            DDPGConfig(
                learning_starts=32,
                buffer_size=1000,
                batch_size=32,
                updates_per_iteration=4,
                hidden_sizes=(32, 32),
                threads=1,
            ),
            seed=0,
        )
    else:
        learner = PPO(env, PPOConfig(torso=algo.split("-")[1], n_steps=16, minibatches=2, threads=1), seed=0)
    learner.start(0)
    for _ in range(3):
        learner.iterate()
    return learner


def _save(tmp_path, algo, learner, env):
    path = tmp_path / "checkpoint.pt"
    save_checkpoint(
        path, algo, learner.cfg.model_dump(), Layout.of(env), learner.net.state_dict(), learner.train_state()
    )
    return path


@pytest.mark.parametrize("algo", ["ppo-gru", "ppo-lstm", "ppo-mlp", "ddpg"])
def test_save_load_gives_identical_actions(tmp_path, algo):
    env = PointGoalVecEnv(4)
    learner = _trained(algo, env)
    path = _save(tmp_path, algo, learner, env)
    live, loaded = Policy(learner.net, Layout.of(env), algo), Policy.load(path, expect=Layout.of(env))
    assert loaded.algo == algo
    obs = env.reset(7)
    for t in range(6):
        if t == 3:
            for p in (live, loaded):
                p.reset(np.array([True, False, True, False]))
        a, b = live.act(obs), loaded.act(obs)
        np.testing.assert_array_equal(a, b)
        assert a.shape == (4, 2)
        assert a.dtype == np.float32
        assert np.all(np.abs(a) <= 2.0)
        obs = env.step(a)[0]


@pytest.mark.parametrize("learnt", [False, True])
def test_policy_carries_and_resets_the_recurrent_state(learnt):
    env = PointGoalVecEnv(2)
    net = _trained("ppo-gru", env).net
    if learnt:  # reset() restores the learnt initial state, not zeros
        net.initial = torch.nn.Parameter(torch.linspace(-0.5, 0.5, net.torso.state_size))
    policy = Policy(net, Layout.of(env), "ppo-gru")
    obs = env.reset(3)
    first = policy.act(obs)
    assert not np.array_equal(policy.act(obs), first)  # the state moved on
    policy.reset(np.array([True, False]))
    again = policy.act(obs)
    np.testing.assert_array_equal(again[0], first[0])  # env 0 starts afresh, env 1 does not
    assert not np.array_equal(again[1], first[1])
    with pytest.raises(InputError, match=r"shape \(B, 4\)"):
        policy.act(obs[:, :3])


def test_mismatched_checkpoint_is_a_clear_error(tmp_path):
    env = PointGoalVecEnv(2)
    path = _save(tmp_path, "ppo-mlp", _trained("ppo-mlp", env), env)
    with pytest.raises(InputError) as e:
        Policy.load(path, expect=Layout.of(PointGoalVecEnv(2, pad=2)))
    assert e.value.file == str(path)
    assert e.value.key == "layout.obs_dim"
    assert e.value.problem == (
        "checkpoint expects 4 observations (layout 'point_goal.v1+0'), the environment gives 6 "
        "(layout 'point_goal.v1+2')"
    )
    layout = Layout.of(env)
    with pytest.raises(InputError, match="checkpoint's action 1 spans \\[-2, 2\\], the environment's \\[-2, 3\\]"):
        load_checkpoint(path, expect=replace(layout, act_high=(2.0, 3.0)))
    with pytest.raises(InputError, match="trained on layout 'point_goal.v1\\+0', the environment's is 'other'"):
        load_checkpoint(path, expect=replace(layout, name="other"))


def test_weights_that_do_not_fit_the_network_are_a_clear_error(tmp_path):
    # a checkpoint of the environment's layout written before the near-field radar inputs: 42 inputs, not 79
    n = 37
    layout = Layout("marine_marl.obs.v1:37", n + 5, 2, (0.0,) * (n + 5), (5.0,) * (n + 5), (-25.0, 0.0), (25.0, 20.0))
    old = PPOConfig(near_field_nm=None)
    path = tmp_path / "old.pt"
    save_checkpoint(
        path,
        "ppo-gru",
        {k: v for k, v in old.model_dump().items() if k != "near_field_nm"},
        layout,
        ActorCritic(layout.obs_low, layout.obs_high, 2, old, n).state_dict(),
    )
    with pytest.raises(InputError) as e:
        Policy.load(path, expect=layout)
    assert e.value.file == str(path)
    assert e.value.key == "weights"
    assert "do not fit the network" in e.value.problem
    assert "torso.core.weight_ih" in e.value.problem


def test_other_observation_bounds_load_and_keep_the_trained_normaliser(tmp_path):
    env = PointGoalVecEnv(2)
    learner = _trained("ppo-mlp", env)
    path = _save(tmp_path, "ppo-mlp", learner, env)
    wider = replace(Layout.of(env), obs_high=(4.0, 4.0, 1.0, 1.0))  # e.g. another chart's distance cap
    obs = env.reset(5)
    np.testing.assert_array_equal(Policy.load(path, expect=wider).act(obs), Policy.load(path).act(obs))


def test_unreadable_or_missing_checkpoint(tmp_path):
    with pytest.raises(InputError, match="checkpoint not found"):
        Policy.load(tmp_path / "none.pt")
    (tmp_path / "junk.pt").write_text("not a checkpoint")
    with pytest.raises(InputError, match="not a readable checkpoint"):
        Policy.load(tmp_path / "junk.pt")
    torch.save({"weights": {}}, tmp_path / "other.pt")
    with pytest.raises(InputError, match="not a marine-marl checkpoint"):
        Policy.load(tmp_path / "other.pt")


def test_save_is_atomic(tmp_path):
    env = PointGoalVecEnv(2)
    learner = _trained("ppo-mlp", env)
    path = _save(tmp_path, "ppo-mlp", learner, env)
    before = path.read_bytes()
    with pytest.raises(Exception):  # noqa: B017 - whatever torch.save raises for an unpicklable object
        save_checkpoint(path, "ppo-mlp", {"bad": lambda: 0}, Layout.of(env), {}, None)
    assert path.read_bytes() == before  # the old checkpoint survives a failed save
    assert [p.name for p in tmp_path.iterdir()] == ["checkpoint.pt"]  # and no temporary file is left


def test_a_config_setting_this_version_does_not_know_is_a_clear_error(tmp_path):
    env = PointGoalVecEnv(2)
    learner = _trained("ppo-gru", env)
    path = tmp_path / "newer.pt"
    save_checkpoint(
        path, "ppo-gru", {**learner.cfg.model_dump(), "burn_in": 8}, Layout.of(env), learner.net.state_dict()
    )
    with pytest.raises(InputError) as e:
        Policy.load(path, expect=Layout.of(env))
    assert e.value.file == str(path)
    assert e.value.key == "config.burn_in"
    assert "another version" in e.value.problem


@pytest.mark.parametrize("setting, value", [("norm_adv", True), ("norm_reward", True), ("ent_coef", 0.0)])
def test_a_retired_setting_at_its_fixed_value_loads_and_at_another_is_refused(tmp_path, setting, value):
    env = PointGoalVecEnv(2)
    learner = PPO(env, PPOConfig(torso="mlp", n_steps=4, minibatches=1), seed=0)
    for saved, loads in ((value, True), (not value if isinstance(value, bool) else 0.01, False)):
        path = tmp_path / f"{setting}_{saved}.pt"
        config = {**learner.cfg.model_dump(), setting: saved}
        save_checkpoint(path, "ppo-mlp", config, Layout.of(env), learner.net.state_dict())
        if loads:
            assert Policy.load(path, expect=Layout.of(env)).act(np.zeros((1, env.obs_dim), np.float32)).shape == (1, 2)
        else:
            with pytest.raises(InputError, match=f"config.{setting}"):
                Policy.load(path, expect=Layout.of(env))


def _flip_a_weight_byte(path):
    """Flip one bit inside the largest tensor's bytes in the checkpoint's (uncompressed) zip archive."""
    with zipfile.ZipFile(path) as z:
        record = max((i for i in z.infolist() if "/data/" in i.filename), key=lambda i: i.file_size)
    data = bytearray(path.read_bytes())
    name_len, extra_len = struct.unpack("<HH", data[record.header_offset + 26 : record.header_offset + 30])
    data[record.header_offset + 30 + name_len + extra_len + record.file_size // 2] ^= 0x01
    path.write_bytes(bytes(data))


def test_a_corrupted_weight_is_refused_and_the_untouched_file_loads(tmp_path):
    env = PointGoalVecEnv(2)
    path = _save(tmp_path, "ppo-mlp", _trained("ppo-mlp", env), env)
    assert Policy.load(path, expect=Layout.of(env)).act(env.reset(0)).shape == (2, 2)
    before = torch.load(path, weights_only=True)["weights"]
    _flip_a_weight_byte(path)
    after = torch.load(path, weights_only=True)["weights"]
    assert sum(not torch.equal(before[k], after[k]) for k in before) == 1  # torch itself loads it silently
    with pytest.raises(InputError) as e:
        Policy.load(path)
    assert e.value.file == str(path)
    assert e.value.problem == "weights do not match their stored hash: the file is corrupted"


def test_a_weight_changed_and_resaved_without_its_hash_is_refused(tmp_path):
    env = PointGoalVecEnv(2)
    path = _save(tmp_path, "ppo-gru", _trained("ppo-gru", env), env)
    ck = torch.load(path, weights_only=True)
    next(iter(ck["weights"].values())).view(-1)[0] += 1e-6
    torch.save(ck, path)
    with pytest.raises(InputError, match="weights do not match their stored hash: the file is corrupted"):
        load_checkpoint(path)


def test_a_checkpoint_without_a_hash_still_loads(tmp_path):
    env = PointGoalVecEnv(2)
    learner = _trained("ppo-mlp", env)
    path = _save(tmp_path, "ppo-mlp", learner, env)
    ck = torch.load(path, weights_only=True)
    del ck["weights_sha256"]
    torch.save(ck, path)  # as checkpoints written before the hash are
    obs = env.reset(1)
    np.testing.assert_array_equal(Policy.load(path).act(obs), Policy(learner.net, Layout.of(env), "ppo-mlp").act(obs))


@pytest.mark.parametrize("name", ["ppo_gru", "ppo_lstm", "ppo_mlp", "ddpg"])
def test_the_shipped_policies_carry_a_hash_that_matches(name):
    path = Path(__file__).resolve().parents[1] / "policies" / f"{name}.pt"
    ck = load_checkpoint(path)
    assert ck["weights_sha256"] == weights_hash(ck["weights"])


def test_weights_that_are_not_tensors_are_refused(tmp_path):
    env = PointGoalVecEnv(2)
    path = _save(tmp_path, "ppo-mlp", _trained("ppo-mlp", env), env)
    ck = torch.load(path, weights_only=True)
    ck["weights"] = {"torso.weight": [1.0, 2.0]}
    torch.save(ck, path)
    with pytest.raises(InputError, match="mapping of names to dense tensors") as e:
        load_checkpoint(path)
    assert e.value.key == "weights"


def test_an_empty_file_is_not_a_checkpoint(tmp_path):
    empty = tmp_path / "empty.pt"
    empty.write_bytes(b"")
    with pytest.raises(InputError, match="not a readable checkpoint"):
        load_checkpoint(empty)
