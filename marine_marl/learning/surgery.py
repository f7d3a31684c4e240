"""Checkpoint surgery: a trained network changed so that training can go on with more inputs.

``add_contacts`` widens a PPO checkpoint trained on the paper's observation to take the radar contacts as well
(``EnvConfig.contacts``, docs/model.md "Radar contacts"). Every weight from a new input is zero, so the widened policy
acts as before until training (``marine-marl train ... --resume`` with ``contacts: true`` under ``waters: {env:}``)
teaches it to use them. ``central_critic`` widens a PPO checkpoint's critic to read the centralised critic's state
(``critic: central``, docs/model.md "Centralised critic"), likewise from zero: its values are the local critic's
until training goes on.
"""

from __future__ import annotations

from dataclasses import replace

import torch

from marine_marl.errors import InputError
from marine_marl.layout import CONTACTS_LAYOUT, Layout, critic_state_dim, has_contacts, radar_dims
from marine_marl.learning.checkpoint import build_net, load_checkpoint, save_checkpoint, saved_config

FIRST_LAYER = {"gru": "torso.core.weight_ih", "lstm": "torso.core.weight_ih", "mlp": "torso.core.0.weight"}


def with_contacts(layout: Layout) -> Layout:
    """``layout`` (``OBS_LAYOUT:n``) with the n radar lines' contacts appended, bounded as the environment bounds
    them: a ship flag in [0, 1], closing and crossing speeds within twice the fastest ship's speed."""
    n = radar_dims(layout.name)
    if not n or has_contacts(layout.name):
        raise InputError(f"layout {layout.name!r} is not the paper's observation of radar lines", key="layout.name")
    s = layout.obs_high[n + 1]  # the OS state after the radar lengths: [rudder, speed, ...] (Eq. 16)
    return replace(
        layout,
        name=f"{CONTACTS_LAYOUT}:{n}",
        obs_dim=layout.obs_dim + 3 * n,
        obs_low=(*layout.obs_low, *[0.0] * n, *[-2.0 * s] * (2 * n)),
        obs_high=(*layout.obs_high, *[1.0] * n, *[2.0 * s] * (2 * n)),
    )


def widen(w: torch.Tensor, n_obs: int, n_new: int) -> torch.Tensor:
    """First-layer weights (out, n_obs + n_near) -> (out, n_obs + n_new + n_near): the network's input is the linear
    map of the observation, then the radar's near-field copy (``ObsNorm``); the contacts join the observation's end."""
    zeros = torch.zeros(w.shape[0], n_new, dtype=w.dtype)
    return torch.cat([w[:, :n_obs], zeros, w[:, n_obs:]], dim=1)


def _ppo_checkpoint(src):
    """The checkpoint ``src`` and its config; InputError for a DDPG one."""
    ck = load_checkpoint(src)
    if ck["algo"] == "ddpg":
        raise InputError(f"widening is written for PPO checkpoints, not {ck['algo']}", file=str(src), key="algo")
    return ck, saved_config(ck, src)


def _widen_moments(train_state, net, name: str, n_in: int, n_new: int) -> None:
    """Adam's moments of the widened weights ``name`` widen with them, at zero."""
    if train_state is not None:
        index = [n for n, _ in net.named_parameters()].index(name)
        moments = train_state["optimizer"]["state"][index]
        for key in ("exp_avg", "exp_avg_sq"):
            moments[key] = widen(moments[key], n_in, n_new)


def add_contacts(src, dst) -> Layout:
    """Write to ``dst`` the PPO checkpoint ``src`` widened to see the radar contacts, its optimizer state with it so
    that training resumes from it; returns the new layout. InputError for a DDPG checkpoint or one that already sees
    them."""
    ck, cfg = _ppo_checkpoint(src)
    if has_contacts(ck["layout"].name):
        raise InputError(
            f"already sees the radar contacts (layout {ck['layout'].name!r})", file=str(src), key="layout.name"
        )
    layout = with_contacts(ck["layout"])
    n_obs, n_new = ck["layout"].obs_dim, layout.obs_dim - ck["layout"].obs_dim
    name = FIRST_LAYER[cfg.torso]
    net = build_net(ck["algo"], cfg, layout)
    weights = {**ck["weights"], name: widen(ck["weights"][name], n_obs, n_new)}
    for buffer in ("norm.center", "norm.inv_half"):  # the new bounds' affine map
        weights[buffer] = net.state_dict()[buffer]
    _widen_moments(ck["train_state"], net, name, n_obs, n_new)
    save_checkpoint(dst, ck["algo"], ck["config"], layout, weights, ck["train_state"])
    return layout


def central_critic(src, dst, critic_ships: int = 6) -> int:
    """Write to ``dst`` the PPO checkpoint ``src`` with a centralised critic that sees ``critic_ships`` other ships,
    every weight from the critic's state zero, its optimizer state with it; returns the critic state's width.
    InputError for a DDPG checkpoint or one whose critic is central already."""
    ck, cfg = _ppo_checkpoint(src)
    if cfg.critic == "central":
        raise InputError("the critic is central already", file=str(src), key="config.critic")
    config = {**ck["config"], "critic": "central", "critic_ships": critic_ships}
    n_new, name = critic_state_dim(critic_ships), "critic.0.weight"
    net = build_net(ck["algo"], saved_config({**ck, "config": config}, src), ck["layout"])
    w = ck["weights"][name]
    weights = {**ck["weights"], name: widen(w, w.shape[1], n_new)}  # the state follows the torso's features
    _widen_moments(ck["train_state"], net, name, w.shape[1], n_new)
    save_checkpoint(dst, ck["algo"], config, ck["layout"], weights, ck["train_state"])
    return n_new
