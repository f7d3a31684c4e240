"""The learner's views of the batched core, each a ``marine_marl.learning.vec_env.VecEnv`` (Gymnasium's next-step
autoreset, per-episode statistics in ``info`` for the rows whose episode ended this step):

- ``OwnShipVecEnv``: one row per environment, its own ship driven, every other ship scripted.
- With ``leg_returns``, an arrival that draws a new goal ends the ship's return (``terminated``) while she sails on:
  the return of a leg is what reaching that goal earns, not what the legs after it would (docs/model.md, "Returns
  per leg").
- ``FleetVecEnv``: one row per ship of every environment, all driven by the caller (one shared policy: parameter
  sharing), each with its own observations, rewards, episode and so recurrent state; an env step is one sample per
  ship that sails.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from marine_marl.controllers import EXTERNAL
from marine_marl.env.config import EnvConfig
from marine_marl.env.hooks import WorldHooks
from marine_marl.env.world import Outcome, World
from marine_marl.scenario import Scenario


class OwnShipVecEnv:
    """B environments stepped together; the caller's actions drive each environment's own ship."""

    def __init__(
        self,
        scenarios: Sequence[Scenario],
        config: EnvConfig | None = None,
        hooks: WorldHooks | None = None,
        leg_returns: bool = False,
    ):
        cfg = (config or EnvConfig()).model_copy(update={"episode_end": "own"})
        self.world = w = World(scenarios, cfg, hooks)
        self.leg_returns = leg_returns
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
        goals = self._own(w.goals_reached)
        res = w.step(self._actions, self._driven, autoreset=True)
        reward = self._own(res.rewards.total)
        terminated, truncated = self._own(res.terminated), self._own(res.truncated)
        reward = np.where(res.reset, 0.0, reward)
        self._return += reward
        self._length += ~res.reset
        ended = terminated | truncated
        info = _episode_info(ended, self._return, self._length, self._own(w.outcome), self._own(w.goals_reached))
        self._return[ended] = 0.0
        self._length[ended] = 0
        if self.leg_returns:
            terminated = terminated | _arrived(goals, self._own(w.goals_reached), res.reset)
        return (
            self._own(res.obs).astype(np.float32),
            reward.astype(np.float32),
            terminated,
            truncated & ~terminated,
            res.reset,
            info,
        )


def _arrived(before: np.ndarray, after: np.ndarray, restarted: np.ndarray) -> np.ndarray:
    """Rows whose ship reached a goal this step and drew a new one (``goals_reached`` went up; a restart sets it to
    0)."""
    return (after > before) & ~restarted


def _episode_info(ended, returns, lengths, outcome, goals_reached) -> dict:
    """The statistics of the episodes that ended (NaN or 0 elsewhere): success is reaching the goal (in training
    waters, at least one goal) without a collision or grounding."""
    nan = np.full(len(ended), np.nan)
    collided = np.isin(outcome, (Outcome.COLLISION, Outcome.GROUNDING))
    success = ~collided & ((outcome == Outcome.GOAL) | (goals_reached > 0))
    return {
        "episode_return": np.where(ended, returns, nan),
        "episode_length": np.where(ended, lengths, 0),
        "success": np.where(ended, success.astype(float), nan),
        "collision": np.where(ended, collided.astype(float), nan),
        "goals_reached": np.where(ended, goals_reached, 0),
    }


class FleetVecEnv:
    """B environments stepped together, every ship driven by the caller: row r is ship ``ship[r]`` of environment
    ``env[r]`` (the real ships only). A ship ends on its own (a collision ends the ships involved, the rest sail on;
    arrival draws a new goal where the hooks say so); its row then waits, flagged ``restarted`` (no learning signal),
    until its environment restarts with every ship ended."""

    def __init__(
        self,
        scenarios: Sequence[Scenario],
        config: EnvConfig | None = None,
        hooks: WorldHooks | None = None,
        leg_returns: bool = False,
    ):
        cfg = (config or EnvConfig()).model_copy(update={"episode_end": "all"})
        self.leg_returns = leg_returns
        scenarios = [sc.with_controllers({s.id: EXTERNAL for s in sc.ships}) for sc in scenarios]
        self.world = w = World(scenarios, cfg, hooks)
        self.env, self.ship = np.nonzero(w.real)
        self.n_envs = len(self.env)  # the learner's rows
        low, high = w.observer.bounds()
        self.obs_low, self.obs_high = low.astype(np.float32), high.astype(np.float32)
        rudder, speed = w.max_rudder_deg[w.real], w.max_speed_kn[w.real]
        self.act_low = np.array([-rudder.min(), 0.0], np.float32)
        self.act_high = np.array([rudder.min(), speed.min()], np.float32)
        self.obs_dim, self.act_dim = len(low), 2
        self.layout = w.layout().name
        self._actions = np.zeros((w.n_envs, w.n_ships, 2))

    def _rows(self, a: np.ndarray) -> np.ndarray:
        return a[self.env, self.ship]

    def reset(self, seed: int) -> np.ndarray:
        obs = self.world.reset(seed)
        self._return = np.zeros(self.n_envs)
        self._length = np.zeros(self.n_envs, np.int64)
        return self._rows(obs).astype(np.float32)

    def step(self, actions: np.ndarray):
        w = self.world
        sailing = self._rows(w.active)  # rows whose action counts this step
        self._actions[self.env, self.ship] = actions
        goals = self._rows(w.goals_reached)
        res = w.step(self._actions, w.real, autoreset=True)
        restarted = ~sailing  # a wait after the ship's end, or its env's restart: no reward, no ending
        reward = self._rows(res.rewards.total)
        terminated, truncated = self._rows(res.terminated), self._rows(res.truncated)
        self._return += reward
        self._length += sailing
        ended = terminated | truncated
        info = _episode_info(ended, self._return, self._length, self._rows(w.outcome), self._rows(w.goals_reached))
        self._return[ended] = 0.0
        self._length[ended] = 0
        if self.leg_returns:
            terminated = terminated | _arrived(goals, self._rows(w.goals_reached), restarted)
        obs = self._rows(res.obs).astype(np.float32)
        return obs, reward.astype(np.float32), terminated, truncated & ~terminated, restarted, info
