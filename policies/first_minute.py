"""A probe of a policy's first turn: its held-out episodes (the first 100 evaluation waters with 2, 4 and 6 TSs, as
``marine-marl evaluate``) run twice, once as they are and once with the own ship's rudder held amidships for the
first ``--steps`` decision steps (12: one minute), the policy fed every observation all along. If the policy's
success depends on bearing away at the start, the second run shows it (docs/benchmarks.md, "The first turn pays").

    python policies/first_minute.py policies/ppo_gru.pt
"""

import argparse

import numpy as np

from marine_marl.env.config import EnvConfig
from marine_marl.env.world import Outcome, World
from marine_marl.evaluation.heldout import heldout_scenarios
from marine_marl.learning.checkpoint import Policy


def endings(policy_path, n_ts: int, hold_steps: int, n_waters: int = 100) -> dict:
    """How the own ship's episodes ended, with its rudder held at 0 for the first ``hold_steps`` steps."""
    w = World(heldout_scenarios(n_waters, n_ts), EnvConfig().model_copy(update={"episode_end": "own"}))
    w.reset(0)
    policy = Policy.load(policy_path)
    rows, own = np.arange(w.n_envs), w.own
    driven = np.zeros((w.n_envs, w.n_ships), bool)
    driven[rows, own] = True
    actions = np.zeros((w.n_envs, w.n_ships, 2))
    while w.active[rows, own].any():  # to the step cap at most
        actions[rows, own] = policy.act(w.observations(policy.contacts)[rows, own])
        if w.steps[0] < hold_steps:
            actions[rows, own, 0] = 0.0
        w.step(actions, driven & w.active)
    out = w.outcome[rows, own]
    return {name: int((out == code).sum()) for code, name in enumerate(Outcome.NAMES) if code}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint")
    parser.add_argument("--steps", type=int, default=12, help="decision steps with the rudder held (12: 1 minute)")
    args = parser.parse_args()
    for n_ts in (2, 4, 6):
        for hold in (0, args.steps):
            print(f"{n_ts} TSs, rudder held for the first {hold:2d} steps:", endings(args.checkpoint, n_ts, hold))
