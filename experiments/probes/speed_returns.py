"""Does the training reward pay for speed? The shipped PPO-GRU on its last stage's training waters (one 1000-step
episode per env), as it drives and with its speed request capped; per reward term its return, undiscounted and
discounted at its γ (0.99), the goals reached and its speed through the action area (docs/experiments.md, "Why the
policy drives at full speed").

    python experiments/probes/speed_returns.py [--cap KN] [--envs 64] [--policy policies/ppo_gru.pt]
"""

from __future__ import annotations

import argparse

import numpy as np
import torch
import yaml

from marine_marl.env.training import TrainingWatersConfig, training_env
from marine_marl.env.world import Outcome
from marine_marl.learning.checkpoint import Policy, load_checkpoint

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--cap", type=float, help="cap on the speed the policy asks, kn (default: none)")
parser.add_argument("--envs", type=int, default=64, help="training waters, one episode each")
parser.add_argument("--policy", default="policies/ppo_gru.pt", help="checkpoint")
parser.add_argument("--recipe", default="experiments/ppo_gru/10_route.yaml", help="its training recipe")
parser.add_argument("--gamma", type=float, default=0.99, help="discount of the discounted returns")
args = parser.parse_args()

torch.set_num_threads(1)
with open(args.recipe) as f:
    waters = yaml.safe_load(f)["waters"] | {"n_envs": args.envs}
world = training_env(TrainingWatersConfig.model_validate(waters), seed=123).world
policy = Policy.of(load_checkpoint(args.policy), args.policy)
rows, own = np.arange(world.n_envs), world.own
obs = world.reset(0)
policy.reset()
driven = np.zeros(world.active.shape, bool)
actions = np.zeros((*world.active.shape, 2))
terms = ("ending", "guided", "colregs", "domain", "path", "total")
ret = {k: np.zeros(world.n_envs) for k in terms}
disc = {k: np.zeros(world.n_envs) for k in terms}
discount, knots, area_steps = 1.0, 0.0, 0
for _ in range(1000):
    sailing = world.active[rows, own].copy()
    if not sailing.any():
        break
    a = policy.act(obs[rows, own].astype(np.float32))
    if args.cap is not None:
        a[:, 1] = np.minimum(a[:, 1], args.cap)
    in_area = sailing & (world.report.n_in_action_area[rows, own] > 0)
    driven[rows, own] = sailing
    actions[rows, own] = a
    res = world.step(actions, driven)
    obs = res.obs
    for k in terms:
        r = getattr(res.rewards, k)[rows, own]
        ret[k] += r
        disc[k] += discount * r
    discount *= args.gamma
    knots += float(world.sog_kn[rows, own][in_area].sum())
    area_steps += int(in_area.sum())
goals = world.goals_reached[rows, own]
collided = np.isin(world.outcome[rows, own], (Outcome.COLLISION, Outcome.GROUNDING))
print(
    f"cap {args.cap} kn, {world.n_envs} envs: goals per episode {goals.mean():.2f}, collided {collided.mean():.3f}, "
    f"speed over ground in the action area {knots / max(area_steps, 1):.2f} kn"
)
for k in terms:
    print(f"  {k:8s} return {ret[k].mean():10.1f}   discounted ({args.gamma:g}) {disc[k].mean():9.1f}")
