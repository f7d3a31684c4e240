"""Throughput benchmarks. ``BENCHMARKS`` maps a name to a function returning result rows (dicts); the environment and
training benchmarks join it as further entries.

Measured here, never asserted in a timed test (README, Performance).
"""

from __future__ import annotations

import os
import platform
import time

import numpy as np

from marine_marl.env import World, parallel_env
from marine_marl.env.training import TrainingWatersConfig, training_env
from marine_marl.learning.bench import bench_learner
from marine_marl.learning.ppo import PPO, PPOConfig
from marine_marl.scenario import load_scenario
from marine_marl.vessel import load_vessel_type
from marine_marl.vessel.disturbances import Disturbances
from marine_marl.vessel.dynamics import MAX_SUBSTEP_S, ShipState, step, substeps, vessel_params, weather_array

DECISION_DT_S = 5.0  # the paper's decision interval (docs/model.md, "Frames, units and time")
DYNAMICS_TARGET_US = 10.0  # per ship per decision step, at 1,024 ships (issue 3)


def _rate(fn, min_time_s: float, repeats: int = 5) -> float:
    """Median calls per second of fn over ``repeats`` blocks of at least min_time_s / repeats each."""
    fn()  # compile and warm the caches
    rates = []
    for _ in range(repeats):
        n, t0 = 0, time.perf_counter()
        while (el := time.perf_counter() - t0) < min_time_s / repeats:
            fn()
            n += 1
        rates.append(n / el)
    return float(np.median(rates))


def _stepper(step, state, params, rudder, speed, weather):
    clock = [0.0]

    def one_step():
        step(state, params, rudder, speed, clock[0], DECISION_DT_S, weather)
        clock[0] += DECISION_DT_S

    return one_step


def bench_dynamics(min_time_s: float = 2.0) -> list[dict]:
    """One 5 s decision step (all substeps) for 1 ship and for 1,024 ships at once, still water and Table 2 weather."""
    vt = load_vessel_type("usv7m")
    n_sub, _ = substeps(DECISION_DT_S)
    rows = []
    for n_envs, n_ships, weather_name in ((1, 1, "still water"), (256, 4, "still water"), (256, 4, "Table 2")):
        params = vessel_params([vt] * n_ships, n_envs)
        weather = weather_array(Disturbances.table2() if weather_name == "Table 2" else None, n_envs)
        state = ShipState.create(n_envs, n_ships, u=vt.max_speed_ms * 0.7)
        rudder = np.full((n_envs, n_ships), 0.1)  # a gentle turn: every force term is live
        speed = np.full((n_envs, n_ships), vt.max_speed_ms * 0.7)
        steps_per_s = _rate(_stepper(step, state, params, rudder, speed, weather), min_time_s)
        ships = n_envs * n_ships
        us_per_ship = 1e6 / (steps_per_s * ships)
        meets = us_per_ship < DYNAMICS_TARGET_US if ships >= 1024 else None
        case = f"{ships} ship{'s' if ships > 1 else ''} ({n_envs} envs x {n_ships}), {weather_name}"
        summary = (
            f"{case:<38s} {steps_per_s * ships * n_sub / 1e6:6.2f} M ship-substeps/s  {us_per_ship:6.2f} µs "
            f"per ship per {DECISION_DT_S:g} s step ({n_sub} x {DECISION_DT_S / n_sub:g} s)"
        )
        if meets is not None:
            summary += f"  target < {DYNAMICS_TARGET_US:g} µs: {'met' if meets else 'NOT met'}"
        rows.append(
            {
                "benchmark": "dynamics",
                "case": case,
                "ships": ships,
                "substeps_per_decision": n_sub,
                "substep_s": DECISION_DT_S / n_sub,
                "max_substep_s": MAX_SUBSTEP_S,
                "ship_substeps_per_s": steps_per_s * ships * n_sub,
                "us_per_ship_per_decision_step": us_per_ship,
                "target_us": DYNAMICS_TARGET_US if meets is not None else None,
                "meets_target": meets,
                "summary": summary,
            }
        )
    return rows


ENV_SCENARIO = "scenarios/table4_nanjing_zhenjiang.yaml"  # 5 ships in the narrow channel (issue 4)
PARALLEL_TARGET = 10_000  # agent-steps/s through the ParallelEnv
BATCHED_TARGET = 100_000  # agent-steps/s through the batched core, 256 environments


def _env_row(case, agent_steps_per_s, target, **extra) -> dict:
    summary = f"{case:<46s} {agent_steps_per_s:10,.0f} agent-steps/s  target {target:,}: " + (
        "met" if agent_steps_per_s >= target else "NOT met"
    )
    return {
        "benchmark": "env",
        "case": case,
        "agent_steps_per_s": agent_steps_per_s,
        "target": target,
        "meets_target": agent_steps_per_s >= target,
        "summary": summary,
        **extra,
    }


def _parallel_stepper(env, seed: int = 0):
    """One step of a PettingZoo ParallelEnv with uniform random actions in each agent's box (reset when every agent
    has ended), and a counter of the agent-steps made: the same harness for this project's env and a reference. All
    agents' actions are drawn in one call: ``Generator.uniform`` per agent, with array bounds, costs about 25 µs, a
    fifth of one of this env's agent-steps."""
    rng = np.random.default_rng(seed)
    row = {a: k for k, a in enumerate(env.possible_agents)}
    low = np.stack([env.action_space(a).low for a in env.possible_agents]).astype(np.float32)
    span = np.stack([env.action_space(a).high for a in env.possible_agents]).astype(np.float32) - low
    env.reset(seed=seed)
    count = [0]

    def parallel_step():
        if not env.agents:
            env.reset(seed=seed)
        draw = low + span * rng.random(low.shape, np.float32)  # every agent's, the live ones taken
        actions = {a: draw[row[a]] for a in env.agents}
        env.step(actions)
        count[0] += len(actions)

    return parallel_step, count


def _batched_stepper(n_envs: int = 256):
    """One autoreset step of the batched core, ``n_envs`` copies of the env benchmark's scenario, every ship driven by
    random actions; and its agent-step counter."""
    sc = _env_scenario()
    world = World([sc] * n_envs)
    world.reset(0)
    rng = np.random.default_rng(0)
    high = np.stack([world.max_rudder_deg, world.max_speed_kn], axis=-1)
    actions = rng.uniform(high * [-1.0, 0.0], high)
    driven = np.ones((n_envs, world.n_ships), bool)
    count = [0]

    def batched_step():
        count[0] += int(world.active.sum())
        world.step(actions, driven, autoreset=True)

    return batched_step, count


def _env_scenario():
    from pathlib import Path

    return load_scenario(Path(__file__).resolve().parents[2] / ENV_SCENARIO)


def bench_env(min_time_s: float = 2.0) -> list[dict]:
    """Full sensing and physics for the 5-ship Nanjing-Zhenjiang scenario, every ship driven by random actions:
    through the ParallelEnv (a batch of one, dict plumbing included) and through the batched core (256 envs,
    autoreset)."""
    sc = _env_scenario()
    rows = [
        _env_row(
            f"ParallelEnv, {len(sc.ships)} ships, 1 env",
            _agent_rate(*_parallel_stepper(parallel_env(sc)), min_time_s),
            PARALLEL_TARGET,
        )
    ]
    rows.append(
        _env_row(
            f"batched core, {len(sc.ships)} ships x 256 envs",
            _agent_rate(*_batched_stepper(), min_time_s),
            BATCHED_TARGET,
        )
    )
    return rows


def _agent_rate(fn, count, min_time_s):
    """Agent-steps per second: ``fn`` adds the agents it stepped to ``count[0]``."""
    fn()
    count[0] = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < min_time_s:
        fn()
    return count[0] / (time.perf_counter() - t0)


COMPARE_TARGETS = {"ParallelEnv": 3.0, "batched core": 30.0}  # times mpe2's agent-steps/s (issue 24)


def compare_mpe2(min_time_s: float = 2.0, rounds: int = 9) -> list[dict] | None:
    """This project's ParallelEnv and batched core against mpe2's ``simple_spread_v4`` (continuous actions, its
    defaults) through the same random-action harness, in ``rounds`` interleaved rounds of min_time_s each, so that
    the machine's noise falls on both alike: the median ratio of agent-steps/s and its range. None without mpe2."""
    try:
        from mpe2 import simple_spread_v4
    except ImportError:
        return None
    ours = _parallel_stepper(parallel_env(_env_scenario()))
    batched = _batched_stepper()
    reference = _parallel_stepper(simple_spread_v4.parallel_env(continuous_actions=True))
    rates: dict[str, list[float]] = {"mpe2": [], "ParallelEnv": [], "batched core": []}
    for _ in range(rounds):
        for name, stepper in (("mpe2", reference), ("ParallelEnv", ours), ("batched core", batched)):
            rates[name].append(_agent_rate(*stepper, min_time_s))
    rows = []
    for name, target in COMPARE_TARGETS.items():
        ratios = np.array(rates[name]) / np.array(rates["mpe2"])  # each round against its own reference
        ratio = float(np.median(ratios))
        rows.append(
            {
                "benchmark": "compare",
                "case": f"{name} / mpe2 simple_spread_v4",
                "ratio_median": ratio,
                "ratio_min": float(ratios.min()),
                "ratio_max": float(ratios.max()),
                "agent_steps_per_s": float(np.median(rates[name])),
                "mpe2_agent_steps_per_s": float(np.median(rates["mpe2"])),
                "rounds": rounds,
                "target_ratio": target,
                "meets_target": ratio >= target,
                "machine": _machine(),
                "summary": f"{name + ' / mpe2 simple_spread_v4':<46s} {ratio:6.2f}x (rounds {ratios.min():.2f}-"
                f"{ratios.max():.2f}x; {np.median(rates[name]):,.0f} vs {np.median(rates['mpe2']):,.0f} "
                f"agent-steps/s)  target {target:g}x: " + ("met" if ratio >= target else "NOT met"),
            }
        )
    return rows


TRAIN_TARGET = 10_000  # env steps/s, end-to-end PPO-GRU training (issue 5)
FLEET_TARGET = 3.0  # agent-steps/s with every ship learning, times the own ship's env-steps/s (issue 21)


def bench_train(min_time_s: float = 2.0) -> list[dict]:
    """End-to-end PPO-GRU training on the training waters (256 generated waters, 1-6 scripted TSs each): rollouts and
    updates together, learning samples per second over whole iterations after a warm-up one. The own ship learning
    (env-steps/s) and every ship learning (``agents: all``, agent-steps/s), their iterations alternated so that the
    machine's noise falls on both alike; the second row gives the ratio."""
    learners = {}
    for agents in ("own", "all"):
        env = training_env(TrainingWatersConfig(agents=agents), seed=0)
        ppo = PPO(env, PPOConfig(torso="gru"), seed=0)
        ppo.start(0)
        ppo.iterate()
        learners[agents] = [ppo, 0, 0.0]  # learner, samples, seconds
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 2 * min_time_s or not all(n for _, n, _ in learners.values()):
        for entry in learners.values():
            t = time.perf_counter()
            rollout = entry[0].collect()
            entry[0].update(rollout)
            entry[1] += int(rollout.valid.sum())  # samples that teach: not a ship's wait for its env's restart
            entry[2] += time.perf_counter() - t
    own_rate = learners["own"][1] / learners["own"][2]
    rows = []
    for agents, (ppo, n, secs) in learners.items():
        rate = n / secs
        unit = "env-steps/s  " if agents == "own" else "agent-steps/s"
        case = f"PPO-GRU training, {ppo.env.world.n_envs} training waters, agents {agents}"
        summary = f"{case:<62s} {rate:10,.0f} {unit}"
        if agents == "own":
            summary += f" target {TRAIN_TARGET:,}: " + ("met" if rate >= TRAIN_TARGET else "NOT met")
        else:
            summary += f" {rate / own_rate:.2f}x agents own; target {FLEET_TARGET:g}x: " + (
                "met" if rate >= FLEET_TARGET * own_rate else "NOT met"
            )
        rows.append(
            {
                "benchmark": "train",
                "case": case,
                "agents": agents,
                "samples_per_s": rate,
                "ratio_to_own": rate / own_rate,
                "summary": summary,
            }
        )
    return rows


def bench_learner_only(min_time_s: float = 2.0) -> list[dict]:
    return bench_learner(min_time_s)


# name -> function(min_time_s) returning rows; each row has "benchmark", "case" and a one-line "summary"
BENCHMARKS = {"dynamics": bench_dynamics, "env": bench_env, "learner": bench_learner_only, "train": bench_train}


def run_benchmarks(names: list[str] | None = None, min_time_s: float = 2.0) -> list[dict]:
    """Rows of every named benchmark (default: all), each case measured for about min_time_s, tagged with the
    machine."""
    return [
        {**row, "machine": _machine()} for name in names or list(BENCHMARKS) for row in BENCHMARKS[name](min_time_s)
    ]


def _machine() -> str:
    return f"{platform.machine()} {platform.system()}, {os.cpu_count()} CPUs"


def format_results(rows: list[dict]) -> str:
    return "\n".join(f"{r['benchmark']:<10s} {r['summary']}" for r in rows) + f"\nmachine: {rows[0]['machine']}"
