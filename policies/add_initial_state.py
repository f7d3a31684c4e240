"""A PPO checkpoint made to learn its initial recurrent state (`learn_initial_state`, docs/model.md "Learnt initial
state"), starting from a cruising state: the state the policy carries after ``--steps`` decision steps in the
scenario's own ship alone (its TSs left out), in open water on its way to the goal. Training resumed from the new
checkpoint (``marine-marl train ... --resume``) then begins every episode from that state instead of zeros, and
learns it on. Prints how the own ship, alone, starts from SRC's initial state (zeros, unless SRC learnt one) and
from the cruising state.

    python policies/add_initial_state.py policies/ppo_gru.pt runs/trh/checkpoint.pt
"""

import argparse

import numpy as np

from marine_marl.env.config import EnvConfig
from marine_marl.env.world import World
from marine_marl.evaluation.runner import with_controllers
from marine_marl.learning.checkpoint import Policy, build_net, load_checkpoint, save_checkpoint, saved_config
from marine_marl.scenario import load_scenario


def own_ship_alone(scenario_path) -> World:
    """The scenario with its TSs left out, the own ship driven from outside, reset."""
    scenario = load_scenario(scenario_path)
    scenario = scenario.model_copy(update={"ships": [s for s in scenario.ships if s.role == "own"]})
    w = World([with_controllers(scenario, {"os": "external"})], EnvConfig())
    w.reset(0)
    return w


def sail_alone(policy: Policy, scenario_path, steps: int):
    """The policy driving the scenario's own ship alone for ``steps`` steps, from the state it has: its state after
    them, and per step the rudder commanded (deg) and the heading off the goal's bearing after it (deg, + to
    starboard)."""
    w = own_ship_alone(scenario_path)
    rudder, off = [], []
    for _ in range(steps):
        action = policy.act(w.observations(policy.contacts)[0])
        w.step(action[None], np.ones((1, 1), bool))
        rudder.append(float(action[0, 0]))
        off.append(-float(np.degrees(w.heading_error[0, 0])))
    return policy.state[0].clone(), rudder, off


def add_initial_state(src, dst, scenario_path, steps: int) -> None:
    ck = load_checkpoint(src)
    if ck["algo"] not in ("ppo-gru", "ppo-lstm"):
        raise SystemExit(f"{src}: a learnt initial state needs a recurrent PPO checkpoint, not {ck['algo']}")
    initial = sail_alone(Policy.load(src), scenario_path, steps)[0]
    old = [n for n, _ in build_net(ck["algo"], saved_config(ck, src), ck["layout"]).named_parameters()]
    config = {**ck["config"], "learn_initial_state": True}
    new = [
        n
        for n, _ in build_net(ck["algo"], saved_config({**ck, "config": config}, src), ck["layout"]).named_parameters()
    ]
    # Adam's state is keyed by parameter position: move each to its place among the new parameters
    opt = ck["train_state"]["optimizer"]
    opt["state"] = {new.index(old[i]): s for i, s in opt["state"].items()}
    opt["param_groups"][0]["params"] = list(range(len(new)))
    save_checkpoint(dst, ck["algo"], config, ck["layout"], {**ck["weights"], "initial": initial}, ck["train_state"])


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("src")
    parser.add_argument("dst")
    parser.add_argument("--scenario", default="scenarios/table3_head_on.yaml")
    parser.add_argument("--steps", type=int, default=200, help="decision steps of cruising (200: 1000 s)")
    args = parser.parse_args()
    add_initial_state(args.src, args.dst, args.scenario, args.steps)
    for name, path in ((f"{args.src}'s initial state", args.src), ("the cruising state", args.dst)):
        _, rudder, off = sail_alone(Policy.load(path), args.scenario, 40)
        print(
            f"from {name}: first rudder {rudder[0]:+.1f} deg; heading off the goal after 1, 10, 40 steps "
            f"{off[0]:+.0f}, {off[9]:+.0f}, {off[39]:+.0f} deg"
        )
