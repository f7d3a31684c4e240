"""Step time against the segment grid's cell (``segment_cell_nm``), which is a speed setting alone: the radar lines and
the land distance are exact whatever the cell, so every episode is the same bit for bit (each case's hash is printed;
docs/experiments.md, "Throughput of the env and of training"). Cases: one env of each paper scenario and of a
benchmark scenario, random actions with autoreset; 256 envs of Table 4; the default training waters (256 envs).
The cells are timed in interleaved rounds, medians of the rounds:

    python experiments/probes/segment_cell.py --cells 0.25 0.5 1.0 --rounds 5
"""

from __future__ import annotations

import argparse
import hashlib
import time
from pathlib import Path

import numpy as np

from marine_marl.env.config import env_config
from marine_marl.env.training import TrainingWatersConfig, training_env
from marine_marl.env.world import World
from marine_marl.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
ONE_ENV = (
    "table3_head_on.yaml",
    "table4_nanjing_zhenjiang.yaml",
    "table5_quanzhou.yaml",
    "table6_zhanjiang.yaml",
    "benchmark/b01_s2751_w05705_ts6.yaml",
)


def world_of(case: str, cell: float) -> World:
    if case == "training waters x256":
        return training_env(TrainingWatersConfig(env={"segment_cell_nm": cell}), 0).world
    name, _, n = case.partition(" x")
    return World([load_scenario(ROOT / "scenarios" / name)] * int(n or 1), env_config(segment_cell_nm=cell))


def stepper(w: World):
    """Random actions for the ships a learner drives (all but scripted traffic), autoreset; a hash of what it sees."""
    w.reset(0)
    rng = np.random.default_rng(0)
    high = np.stack([w.max_rudder_deg, w.max_speed_kn], axis=-1)
    h = hashlib.sha256()

    def block(steps: int) -> float:
        t0 = time.perf_counter()
        for _ in range(steps):
            driven = (w.is_own | w.external | ~w.pass_through_ts) & w.active
            res = w.step(rng.uniform(high * [-1.0, 0.0], high), driven, autoreset=True)
            h.update(res.obs.tobytes())
        return (time.perf_counter() - t0) / steps * 1e3

    return block, h


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cells", type=float, nargs="+", default=[0.25, 0.5, 1.0])
    p.add_argument("--rounds", type=int, default=5)
    args = p.parse_args()
    cases = [*ONE_ENV, "table4_nanjing_zhenjiang.yaml x256", "training waters x256"]
    for case in cases:
        batched = "x256" in case
        runs = {c: stepper(world_of(case, c)) for c in args.cells}
        times: dict[float, list[float]] = {c: [] for c in args.cells}
        for r in range(args.rounds):
            for c in args.cells if r % 2 == 0 else reversed(args.cells):
                times[c].append(runs[c][0](5 if batched else 60))
        hashes = {runs[c][1].hexdigest()[:12] for c in args.cells}
        row = ", ".join(f"{c} nm {np.median(times[c]):.3f} ms" for c in args.cells)
        print(f"{case}: {row}; {'same episodes' if len(hashes) == 1 else 'EPISODES DIFFER'} ({', '.join(hashes)})")


if __name__ == "__main__":
    main()
