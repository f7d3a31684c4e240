"""The learner's view of the batched core: one own ship per environment is driven, every other ship is scripted.

Implements ``marine_marl.learning.vec_env.VecEnv``: observations (B, 42; 153 with radar contacts) of each
environment's own ship, Gymnasium's next-step autoreset, and per-episode statistics in ``info`` for the environments
whose episode ended this step.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from marine_marl.env.config import EnvConfig
from marine_marl.env.hooks import WorldHooks
from marine_marl.env.world import Outcome, World
from marine_marl.scenario import Scenario


class OwnShipVecEnv:
    """B environments stepped together; the caller's actions drive each environment's own ship."""

    def __init__(self, scenarios: Sequence[Scenario], config: EnvConfig | None = None, hooks: WorldHooks | None = None):
        cfg = (config or EnvConfig()).model_copy(update={"episode_end": "own"})
        self.world = w = World(scenarios, cfg, hooks)
        self.n_envs = w.n_envs
        self._rows = np.arange(w.n_envs)
        low, high = w.observer.bounds()
        self.obs_low, self.obs_high = low.astype(np.float32), high.astype(np.float32)
        own_rudder, own_speed = w.max_rudder_deg[self._rows, w.own], w.max_speed_kn[self._rows, w.own]
        self.act_low = np.array([-own_rudder.min(), 0.0], np.float32)
        self.act_high = np.array([own_rudder.min(), own_speed.min()], np.float32)
        self.obs_dim, self.act_dim = len(low), 2
        self.layout = w.layout().name
        self._driven = np.zeros((w.n_envs, w.n_ships), bool)
        self._actions = np.zeros((w.n_envs, w.n_ships, 2))

    def _own(self, a: np.ndarray) -> np.ndarray:
        return a[self._rows, self.world.own]

    def reset(self, seed: int) -> np.ndarray:
        obs = self.world.reset(seed)
        self._return = np.zeros(self.n_envs)
        self._length = np.zeros(self.n_envs, np.int64)
        return self._own(obs).astype(np.float32)

    def step(self, actions: np.ndarray):
        w = self.world
        own = w.own
        self._driven[:] = False
        self._driven[self._rows, own] = w.active[self._rows, own]
        self._actions[self._rows, own] = actions
        res = w.step(self._actions, self._driven, autoreset=True)
        reward = self._own(res.rewards.total)
        terminated, truncated = self._own(res.terminated), self._own(res.truncated)
        reward = np.where(res.reset, 0.0, reward)
        self._return += reward
        self._length += ~res.reset
        ended = terminated | truncated
        outcome = self._own(w.outcome)
        nan = np.full(self.n_envs, np.nan)
        collided = np.isin(outcome, (Outcome.COLLISION, Outcome.GROUNDING))
        # success: the own ship reached its goal (or, in training waters, at least one goal) and did not collide
        success = ~collided & ((outcome == Outcome.GOAL) | (self._own(w.goals_reached) > 0))
        info = {
            "episode_return": np.where(ended, self._return, nan),
            "episode_length": np.where(ended, self._length, 0),
            "success": np.where(ended, success.astype(float), nan),
            "collision": np.where(ended, collided.astype(float), nan),
            "goals_reached": np.where(ended, self._own(w.goals_reached), 0),
        }
        self._return[ended] = 0.0
        self._length[ended] = 0
        return (
            self._own(res.obs).astype(np.float32),
            reward.astype(np.float32),
            terminated,
            truncated,
            res.reset,
            info,
        )
