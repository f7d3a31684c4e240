"""The Gaussian mean of a PPO policy's speed action, in the network's [-1, 1] units (the box's edge is 1), on the
own ship's steps of some scenarios, split by whether a TS is in its action area (docs/model.md, "Action bound").
The speed action is put in force whenever a TS is in the action area (``speed_authority: action_area``), standing on
too, so that inside it the mean is what drives the ship.

    python policies/speed_mean.py policies/ppo_gru.pt scenarios/table3_*.yaml scenarios/benchmark/b1[0-4]*_ts4.yaml
"""

import sys

import numpy as np

from marine_marl.env.config import EnvConfig
from marine_marl.env.world import World
from marine_marl.evaluation.runner import with_controllers
from marine_marl.learning.checkpoint import Policy
from marine_marl.learning.vec_env import unit_to_box
from marine_marl.scenario import load_scenario

EVERY_ACTION_AREA = EnvConfig(speed_authority="action_area", transit_autopilot=False)  # the policy steers throughout


def speed_means(policy_path, scenario_paths) -> tuple[np.ndarray, np.ndarray]:
    """Per own-ship step: the speed mean and whether a TS was in the action area."""
    policy, means, inside = Policy.load(policy_path), [], []
    for path in scenario_paths:
        w = World([with_controllers(load_scenario(path), {"os": "external"})], EVERY_ACTION_AREA)
        w.reset(0)
        policy.reset()
        own = int(w.own[0])
        driven = np.zeros((1, w.n_ships), bool)
        driven[0, own] = True
        while w.active[0, own]:
            u = policy.mean(w.observations(policy.contacts)[0, own : own + 1])
            actions = np.zeros((1, w.n_ships, 2))
            actions[0, own] = unit_to_box(u, policy.act_low, policy.act_high)[0]
            means.append(float(u[0, 1]))
            inside.append(bool(w.report.n_in_action_area[0, own] > 0))
            w.step(actions, driven)
    return np.array(means), np.array(inside)


if __name__ == "__main__":
    means, inside = speed_means(sys.argv[1], sys.argv[2:])
    for name, m in (("outside the action area", ~inside), ("inside the action area", inside)):
        x = means[m]
        print(
            f"{name}: {len(x)} steps, speed mean min {x.min():.2f}, 5th percentile {np.percentile(x, 5):.2f}, "
            f"median {np.median(x):.2f}"
        )
