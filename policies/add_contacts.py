"""A PPO checkpoint widened to take the radar contacts (`EnvConfig.contacts`, docs/model.md "Radar contacts"): every
weight from a new input is zero, so the policy acts as before until training (``marine-marl train ... --resume`` with
``contacts: true`` under ``waters: {env:}``) teaches it to use them. Prints the largest difference, over a Table 3
run, between SRC's actions and DST's, which sees the contacts.

    python policies/add_contacts.py runs/ppo_gru_s0/checkpoint.pt runs/ppo_gru_ct/checkpoint.pt
"""

import argparse
from dataclasses import replace

import numpy as np
import torch

from marine_marl.env.config import EnvConfig
from marine_marl.env.world import World
from marine_marl.evaluation.runner import with_controllers
from marine_marl.layout import has_contacts
from marine_marl.learning.checkpoint import Policy, build_net, load_checkpoint, save_checkpoint, saved_config
from marine_marl.scenario import load_scenario

FIRST_LAYER = {"gru": "torso.core.weight_ih", "lstm": "torso.core.weight_ih", "mlp": "torso.core.0.weight"}


def widen(w: torch.Tensor, n_obs: int, n_new: int) -> torch.Tensor:
    """First-layer weights (out, n_obs + n_near) -> (out, n_obs + n_new + n_near): the network's input is the linear
    map of the observation, then the radar's near-field copy (``ObsNorm``); the contacts join the observation's end."""
    zeros = torch.zeros(w.shape[0], n_new, dtype=w.dtype)
    return torch.cat([w[:, :n_obs], zeros, w[:, n_obs:]], dim=1)


def add_contacts(src, dst, scenario_path) -> None:
    ck = load_checkpoint(src)
    cfg = saved_config(ck, src)
    if ck["algo"] == "ddpg":
        raise SystemExit(f"{src}: widening is written for PPO checkpoints, not {ck['algo']}")
    if has_contacts(ck["layout"].name):
        raise SystemExit(f"{src}: already sees the radar contacts (layout {ck['layout'].name!r})")
    world = World([load_scenario(scenario_path)], EnvConfig(contacts=True))
    wide = world.layout()
    layout = replace(wide, act_low=ck["layout"].act_low, act_high=ck["layout"].act_high)
    n_obs, n_new = ck["layout"].obs_dim, layout.obs_dim - ck["layout"].obs_dim
    name = FIRST_LAYER[cfg.torso]
    net = build_net(ck["algo"], cfg, layout)
    weights = {**ck["weights"], name: widen(ck["weights"][name], n_obs, n_new)}
    for buffer in ("norm.center", "norm.inv_half"):  # the new bounds' affine map
        weights[buffer] = net.state_dict()[buffer]
    train_state = ck["train_state"]
    if train_state is not None:  # Adam's moments of the widened weights widen with them, at zero
        index = [n for n, _ in net.named_parameters()].index(name)
        moments = train_state["optimizer"]["state"][index]
        for key in ("exp_avg", "exp_avg_sq"):
            moments[key] = widen(moments[key], n_obs, n_new)
    save_checkpoint(dst, ck["algo"], ck["config"], layout, weights, train_state)


def largest_difference(src, dst, scenario_path) -> float:
    """The largest difference (action units) between the two policies' actions over the scenario's run by SRC."""
    world = World([with_controllers(load_scenario(scenario_path), {"os": "external"})], EnvConfig(contacts=True))
    old, new = Policy.load(src), Policy.load(dst)
    own = world.own[0]
    driven = np.arange(world.n_ships)[None] == own
    obs, worst = world.reset(0), 0.0
    while world.active[0, own]:
        a_old, a_new = old.act(obs[0, own : own + 1, : old.layout.obs_dim]), new.act(obs[0, own : own + 1])
        worst = max(worst, float(np.abs(a_old - a_new).max()))
        actions = np.zeros((1, world.n_ships, 2))
        actions[0, own] = a_old[0]
        obs = world.step(actions, driven).obs
    return worst


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("src")
    parser.add_argument("dst")
    parser.add_argument("--scenario", default="scenarios/table3_head_on.yaml")
    args = parser.parse_args()
    add_contacts(args.src, args.dst, args.scenario)
    worst = largest_difference(args.src, args.dst, args.scenario)
    print(f"largest action difference over {args.scenario}: {worst:.2g}")
