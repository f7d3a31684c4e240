"""Paired A/B timing of two trees of this project: one worker process per tree, asked in turn for a short block of
steps (the order swapped every round), so that the machine's drift, which on the shared 2-core machine moves a
step's time by 1.5x within minutes, falls on both alike. Prints each tree's median and the median of the rounds'
ratios (docs/experiments.md, "Throughput of the env and of training"):

    git worktree add /tmp/base REV
    python experiments/probes/ab_step_time.py /tmp/base . --case parallel --rounds 200

Cases: ``parallel``, the ParallelEnv of the Table 4 scenario with fixed actions and all five ships live (µs a step);
``dynamics``, the ship dynamics of those five ships, Table 2's weather (µs a step); ``batched``, the batched core of
256 such envs with random actions and autoreset (ms a step); ``training``, the default training waters (256 envs,
2-6 TSs) with random actions for the ships a learner drives (ms a step).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np


def block_timer(case: str):
    """A function that times one block of ``case``'s steps."""
    if case == "parallel":
        from marine_marl.env import parallel_env
        from marine_marl.evaluation.bench import _env_scenario

        env = parallel_env(_env_scenario())
        actions = {a: np.array([3.0, 12.0], np.float32) for a in env.possible_agents}

        def block():
            env.reset(seed=0)
            for _ in range(5):
                env.step(actions)
            t0 = time.perf_counter()
            for _ in range(40):
                env.step(actions)
            return (time.perf_counter() - t0) / 40 * 1e6

    elif case == "dynamics":
        from marine_marl.vessel import load_vessel_type
        from marine_marl.vessel.disturbances import Disturbances
        from marine_marl.vessel.dynamics import ShipState, step, vessel_params, weather_array

        vt = load_vessel_type("usv7m")
        state = ShipState.create(1, 5, u=vt.max_speed_ms * 0.7)
        params, weather = vessel_params([vt] * 5, 1), weather_array(Disturbances.table2(), 1)
        rudder, speed = np.full((1, 5), 0.1), np.full((1, 5), vt.max_speed_ms * 0.7)

        def block():
            t0 = time.perf_counter()
            for _ in range(40):
                step(state, params, rudder, speed, 0.0, 5.0, weather)
            return (time.perf_counter() - t0) / 40 * 1e6

    elif case == "training":
        from marine_marl.env.training import TrainingWatersConfig, training_env

        w = training_env(TrainingWatersConfig(), 0).world
        w.reset(0)
        rng = np.random.default_rng(0)
        high = np.stack([w.max_rudder_deg, w.max_speed_kn], axis=-1)

        def block():
            t0 = time.perf_counter()
            for _ in range(5):
                w.step(rng.uniform(high * [-1.0, 0.0], high), (w.is_own | w.external) & w.active, autoreset=True)
            return (time.perf_counter() - t0) / 5 * 1e3

    else:
        from marine_marl.evaluation.bench import _batched_stepper

        batched, _ = _batched_stepper()

        def block():
            t0 = time.perf_counter()
            for _ in range(5):
                batched()
            return (time.perf_counter() - t0) / 5 * 1e3

    return block


def worker(case: str) -> None:
    block = block_timer(case)
    block()  # compiled
    block()  # warm
    for _ in sys.stdin:
        print(block(), flush=True)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("tree_a", type=Path)
    p.add_argument("tree_b", type=Path)
    p.add_argument("--case", choices=("parallel", "dynamics", "batched", "training"), default="parallel")
    p.add_argument("--rounds", type=int, default=200)
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.worker:
        return worker(args.case)
    trees = [args.tree_a.resolve(), args.tree_b.resolve()]
    procs = [
        subprocess.Popen(
            [sys.executable, str(Path(__file__).resolve()), str(t), str(t), "--case", args.case, "--worker"],
            cwd=t,
            env={**os.environ, "PYTHONPATH": str(t)},  # each worker imports its own tree
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        for t in trees
    ]
    times: list[list[float]] = [[], []]
    for r in range(args.rounds):
        for k in (0, 1) if r % 2 == 0 else (1, 0):
            procs[k].stdin.write("go\n")
            procs[k].stdin.flush()
            times[k].append(float(procs[k].stdout.readline()))
    for proc in procs:
        proc.stdin.close()
        proc.wait()
    a, b = np.array(times[0]), np.array(times[1])
    unit = "ms" if args.case in ("batched", "training") else "µs"
    print(
        f"{args.case}: {trees[0]} {np.median(a):.1f} {unit}, {trees[1]} {np.median(b):.1f} {unit}; "
        f"A/B median of the rounds' ratios {np.median(a / b):.3f} ({args.rounds} rounds)"
    )


if __name__ == "__main__":
    main()
