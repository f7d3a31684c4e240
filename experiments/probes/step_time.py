"""Time a step of the Table 4 scenario: the ParallelEnv with fixed actions and all five ships live, the batched core
(256 envs, autoreset, random actions), and the ship dynamics alone (256 x 5 ships, Table 2 weather); medians over
blocks. And the agents live per step under ``bench --compare mpe2``'s random actions. Run it against another tree
by putting that tree first on the path, alternating the trees (docs/experiments.md, "Throughput of the env and of
training"):

    PYTHONPATH=TREE python experiments/probes/step_time.py
"""

from __future__ import annotations

import time

import numpy as np

from marine_marl.env import parallel_env
from marine_marl.evaluation.bench import _batched_stepper, _env_scenario, _parallel_stepper
from marine_marl.vessel import load_vessel_type
from marine_marl.vessel.disturbances import Disturbances
from marine_marl.vessel.dynamics import ShipState, step, vessel_params, weather_array


def median_us(fn, blocks: int, calls: int, before=None) -> float:
    times = []
    for _ in range(blocks):
        if before is not None:
            before()
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        times.append((time.perf_counter() - t0) / calls * 1e6)
    return float(np.median(times))


env = parallel_env(_env_scenario())
actions = {a: np.array([3.0, 12.0], np.float32) for a in env.possible_agents}


def fresh():  # 20 steps in, every ship still sailing through the 60 timed ones
    env.reset(seed=0)
    for _ in range(20):
        env.step(actions)


parallel = median_us(lambda: env.step(actions), 25, 60, fresh)
assert len(env.agents) == len(env.possible_agents)
batched, _ = _batched_stepper()
batched()
core = median_us(batched, 5, 30)
vt = load_vessel_type("usv7m")
state = ShipState.create(256, 5, u=vt.max_speed_ms * 0.7)
params, weather = vessel_params([vt] * 5, 256), weather_array(Disturbances.table2(), 256)
rudder, speed = np.full((256, 5), 0.1), np.full((256, 5), vt.max_speed_ms * 0.7)
step(state, params, rudder, speed, 0.0, 5.0, weather)
dynamics = median_us(lambda: step(state, params, rudder, speed, 0.0, 5.0, weather), 8, 20)
random_step, count = _parallel_stepper(parallel_env(_env_scenario()))
for _ in range(5000):
    random_step()
print(f"agents live per step under random actions: {count[0] / 5000:.2f}")
print(f"ParallelEnv step {parallel:.0f} µs | batched core {core / 1e3:.2f} ms | dynamics {dynamics / 1e3:.2f} ms")
