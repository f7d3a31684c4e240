"""A copy of a PPO checkpoint with its speed action moved: the Gaussian mean shifted by SHIFT in the network's [-1, 1]
units (through the bias of the actor's last layer) and the standard deviation set to STD, the optimizer state kept
so that ``marine-marl train --resume`` goes on from it. The probe behind docs/benchmarks.md, "Speed pays": the
shipped PPO-GRU's mean at the box's edge (20 kn) moved to 14 kn and trained on.

    python policies/shift_speed.py policies/ppo_gru.pt runs/speed/checkpoint.pt --shift -0.6 --std 0.25
"""

import argparse
import math

from marine_marl.learning.checkpoint import load_checkpoint, save_checkpoint

SPEED = 1  # the action is [rudder, speed] (Eq. 17)


def shift_speed(src, dst, shift: float, std: float) -> None:
    ck = load_checkpoint(src)
    if not ck["algo"].startswith("ppo"):
        raise SystemExit(f"{src}: a Gaussian speed action needs a PPO checkpoint, not {ck['algo']}")
    weights = dict(ck["weights"])
    last_bias = [k for k in weights if k.startswith("actor.") and k.endswith(".bias")][-1]
    weights[last_bias] = weights[last_bias].clone()
    weights[last_bias][SPEED] += shift
    weights["log_std"] = weights["log_std"].clone()
    weights["log_std"][SPEED] = math.log(std)
    save_checkpoint(dst, ck["algo"], ck["config"], ck["layout"], weights, ck["train_state"])


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("src")
    parser.add_argument("dst")
    parser.add_argument("--shift", type=float, required=True, help="added to the speed mean, [-1, 1] units")
    parser.add_argument("--std", type=float, required=True, help="the speed's standard deviation, [-1, 1] units")
    args = parser.parse_args()
    shift_speed(args.src, args.dst, args.shift, args.std)
