"""The learner's own cost per env step (rollout inference + update), measured on the toy env padded to the real layout's
size (42 observations, 2 actions, 256 envs), with the env's time taken out. End to end, training runs at about
1 / (1 / env_rate + 1 / learner_rate) env steps/s.

``bench_learner`` has the shape of the entries of ``evaluation.bench.BENCHMARKS``: function(min_time_s) -> rows.
"""

from __future__ import annotations

import time

import numpy as np

from marine_marl.learning.ppo import PPO, PPOConfig
from marine_marl.learning.vec_env import PointGoalVecEnv


class _TimedEnv:
    """The toy env with the seconds spent in ``step`` added up in ``env_s``."""

    def __init__(self, env):
        self.env, self.env_s = env, 0.0

    def __getattr__(self, name):
        return getattr(self.env, name)

    def step(self, actions):
        t0 = time.perf_counter()
        out = self.env.step(actions)
        self.env_s += time.perf_counter() - t0
        return out


def bench_learner(
    min_time_s: float = 2.0, torsos=("gru",), n_envs: int = 256, obs_dim: int = 42, config: dict | None = None
) -> list[dict]:
    """Per torso: a warm-up iteration, then iterations until ``min_time_s`` has passed (at least one); medians of
    the rollout's inference time (collection minus env time) and of the update time."""
    rows = []
    for torso in torsos:
        cfg = PPOConfig(**{**(config or {}), "torso": torso})
        env = _TimedEnv(PointGoalVecEnv(n_envs, max_steps=200, pad=obs_dim - 4))
        ppo = PPO(env, cfg, seed=0)
        ppo.start(0)
        ppo.update(ppo.collect())
        inference, update, t_start = [], [], time.perf_counter()
        while not inference or time.perf_counter() - t_start < min_time_s:
            env.env_s = 0.0
            t0 = time.perf_counter()
            ro = ppo.collect()
            t1 = time.perf_counter()
            ppo.update(ro)
            inference.append(t1 - t0 - env.env_s)
            update.append(time.perf_counter() - t1)
        samples = cfg.n_steps * n_envs
        inf_s, upd_s = float(np.median(inference)), float(np.median(update))
        rate = samples / (inf_s + upd_s)
        case = f"PPO-{torso.upper()} learner, {n_envs} envs x {cfg.n_steps} steps, obs {obs_dim}"
        rows.append(
            {
                "benchmark": "learner",
                "case": case,
                "torso": torso,
                "n_envs": n_envs,
                "n_steps": cfg.n_steps,
                "epochs": cfg.epochs,
                "minibatches": cfg.minibatches,
                "threads": cfg.threads,
                "samples_per_iteration": samples,
                "rollout_inference_s": inf_s,
                "update_s": upd_s,
                "learner_us_per_env_step": 1e6 / rate,
                "learner_env_steps_per_s": rate,
                "summary": (
                    f"{case:<46s} {rate:10,.0f} env-steps/s learner-only ({1e6 / rate:.1f} µs/step: inference "
                    f"{inf_s:.2f} s + update {upd_s:.2f} s per {samples:,} samples)"
                ),
            }
        )
    return rows
