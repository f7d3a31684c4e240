"""Checkpoint surgery: a network widened to take the radar contacts, or its critic the centralised state, acts as
before, and trains on from there."""

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from marine_marl.cli import main
from marine_marl.errors import InputError
from marine_marl.layout import CONTACTS_LAYOUT, N_OS_STATE, OBS_LAYOUT, Layout
from marine_marl.learning.checkpoint import Policy, build_net, load_checkpoint, make_config, save_checkpoint
from marine_marl.learning.surgery import FIRST_LAYER, add_contacts

N_LINES, MAX_SPEED = 4, 20.0
NARROW = Layout(
    f"{OBS_LAYOUT}:{N_LINES}",
    N_LINES + N_OS_STATE,
    2,
    (0.0,) * N_LINES + (-25.0, 0.0, -180.0, 0.0, 0.0),
    (5.0,) * N_LINES + (25.0, MAX_SPEED, 180.0, 12.0, 1.0),
    (-25.0, 0.0),
    (25.0, MAX_SPEED),
)


def _checkpoint(path, algo: str) -> None:
    """A small freshly built network on NARROW, its optimizer a step on so that Adam's moments are not zero."""
    torch.manual_seed(0)
    config = {"hidden": 8, "head_sizes": (8,)} if algo != "ddpg" else {"hidden_sizes": (8, 8)}
    net = build_net(algo, make_config(algo, config), NARROW)
    adam = torch.optim.Adam(net.parameters())
    for p in net.parameters():
        p.grad = torch.randn_like(p)
    adam.step()
    save_checkpoint(path, algo, config, NARROW, net.state_dict(), {"optimizer": adam.state_dict()})


def _observations(rng, n_envs: int, contacts: bool) -> np.ndarray:
    low, high = np.array(NARROW.obs_low), np.array(NARROW.obs_high)
    obs = rng.uniform(low, high, (n_envs, len(low)))
    if not contacts:
        return obs
    flags = (rng.random((n_envs, N_LINES)) < 0.5).astype(float)
    speeds = rng.uniform(-2.0 * MAX_SPEED, 2.0 * MAX_SPEED, (n_envs, 2 * N_LINES))
    return np.hstack([obs, flags, speeds])


@pytest.mark.parametrize("algo", ["ppo-gru", "ppo-lstm", "ppo-mlp"])
def test_zero_weights_from_the_contacts_leave_the_actions_as_they_were(tmp_path, algo):
    src, dst = tmp_path / "narrow.pt", tmp_path / "wide.pt"
    _checkpoint(src, algo)
    wide = add_contacts(src, dst)
    assert wide == load_checkpoint(dst)["layout"]
    assert wide.name == f"{CONTACTS_LAYOUT}:{N_LINES}"
    assert wide.obs_dim == NARROW.obs_dim + 3 * N_LINES
    assert wide.obs_low == NARROW.obs_low + (0.0,) * N_LINES + (-2.0 * MAX_SPEED,) * (2 * N_LINES)
    assert wide.obs_high == NARROW.obs_high + (1.0,) * N_LINES + (2.0 * MAX_SPEED,) * (2 * N_LINES)
    assert (wide.act_low, wide.act_high) == (NARROW.act_low, NARROW.act_high)
    # the widened policy, fed observations with contacts, acts as the source fed the plain ones, step after step
    old, new = Policy.load(src), Policy.load(dst)
    rng = np.random.default_rng(0)
    for _ in range(8):
        obs = _observations(rng, 3, contacts=True)
        np.testing.assert_allclose(new.act(obs), old.act(obs[:, : NARROW.obs_dim]), rtol=0, atol=1e-4)
    # Adam's moments widen with the weights, at zero, and the learner steps with them
    ck_src, ck_dst = load_checkpoint(src), load_checkpoint(dst)
    net = build_net(algo, make_config(algo, ck_dst["config"]), wide)
    net.load_state_dict(ck_dst["weights"])
    index = [n for n, _ in net.named_parameters()].index(FIRST_LAYER[algo.split("-")[1]])
    for key in ("exp_avg", "exp_avg_sq"):
        before, after = (ck["train_state"]["optimizer"]["state"][index][key] for ck in (ck_src, ck_dst))
        n_obs = NARROW.obs_dim
        assert torch.equal(after[:, :n_obs], before[:, :n_obs])
        assert torch.equal(after[:, -N_LINES:], before[:, n_obs:])
        assert not after[:, n_obs : n_obs + 3 * N_LINES].any()
    adam = torch.optim.Adam(net.parameters())
    adam.load_state_dict(ck_dst["train_state"]["optimizer"])
    for p in net.parameters():
        p.grad = torch.ones_like(p)
    adam.step()  # a moment of the wrong shape would raise here


def test_only_a_ppo_checkpoint_of_the_plain_observation_is_widened(tmp_path):
    _checkpoint(tmp_path / "ppo.pt", "ppo-gru")
    add_contacts(tmp_path / "ppo.pt", tmp_path / "wide.pt")
    with pytest.raises(InputError, match="already sees the radar contacts"):
        add_contacts(tmp_path / "wide.pt", tmp_path / "again.pt")
    _checkpoint(tmp_path / "ddpg.pt", "ddpg")
    with pytest.raises(InputError, match="PPO checkpoints, not ddpg"):
        add_contacts(tmp_path / "ddpg.pt", tmp_path / "wide_ddpg.pt")


def test_checkpoint_add_contacts_command(tmp_path):
    src, dst = tmp_path / "narrow.pt", tmp_path / "wide.pt"
    _checkpoint(src, "ppo-gru")
    runner = CliRunner()
    result = runner.invoke(main, ["checkpoint", "add-contacts", str(src), str(dst)])
    assert result.exit_code == 0, result.output
    assert f"{CONTACTS_LAYOUT}:{N_LINES}" in result.output
    assert load_checkpoint(dst)["layout"].obs_dim == 21
    again = runner.invoke(main, ["checkpoint", "add-contacts", str(dst), str(tmp_path / "again.pt")])
    assert again.exit_code == 1
    assert "already sees the radar contacts" in again.output


def test_a_critic_made_central_values_as_before_and_trains_on(tmp_path):
    from marine_marl.layout import critic_state_dim

    src, dst = tmp_path / "local.pt", tmp_path / "central.pt"
    _checkpoint(src, "ppo-gru")
    result = CliRunner().invoke(main, ["checkpoint", "central-critic", str(src), str(dst), "--critic-ships", "2"])
    assert result.exit_code == 0, result.output
    n = critic_state_dim(2)
    ck_src, ck_dst = load_checkpoint(src), load_checkpoint(dst)
    assert ck_dst["config"]["critic"] == "central" and ck_dst["config"]["critic_ships"] == 2
    old = build_net("ppo-gru", make_config("ppo-gru", ck_src["config"]), NARROW)
    new = build_net("ppo-gru", make_config("ppo-gru", ck_dst["config"]), NARROW)
    old.load_state_dict(ck_src["weights"])
    new.load_state_dict(ck_dst["weights"])
    rng = np.random.default_rng(0)
    obs = torch.as_tensor(_observations(rng, 3, contacts=False)[None], dtype=torch.float32).expand(4, 3, -1)
    starts, state = torch.zeros(4, 3, dtype=torch.bool), old.initial_state(3)
    seen = torch.as_tensor(rng.uniform(-1, 1, (4, 3, n)), dtype=torch.float32)
    mean_old, value_old, _ = old(obs, state, starts)
    mean_new, value_new, _ = new(obs, state, starts, seen)
    torch.testing.assert_close(mean_new, mean_old, rtol=0, atol=0)
    torch.testing.assert_close(value_new, value_old, rtol=0, atol=1e-6)  # the state's weights are zero
    index = [k for k, _ in new.named_parameters()].index("critic.0.weight")
    moments = ck_dst["train_state"]["optimizer"]["state"][index]
    assert moments["exp_avg"].shape == (8, 8 + n) and not moments["exp_avg"][:, 8:].any()
    adam = torch.optim.Adam(new.parameters())
    adam.load_state_dict(ck_dst["train_state"]["optimizer"])
    for p in new.parameters():
        p.grad = torch.ones_like(p)
    adam.step()  # a moment of the wrong shape would raise here
    again = CliRunner().invoke(main, ["checkpoint", "central-critic", str(dst), str(tmp_path / "again.pt")])
    assert again.exit_code == 1 and "central already" in again.output
