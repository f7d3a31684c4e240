"""What the learners need from an environment: a batch of B environments stepped together (``VecEnv``), plus a tiny
numpy toy that honours the same contract, for tests and for the learner benchmark.

Semantics (Gymnasium's NEXT-STEP autoreset), for every environment b of the batch:

- ``reset(seed)`` starts every environment and returns the first observations, (B, obs_dim) float32.
- ``step(actions)`` takes (B, act_dim) actions in the box [act_low, act_high] and returns
  ``(obs, reward, terminated, truncated, restarted, info)``: obs (B, obs_dim) float32, reward (B,) float, the three
  flags (B,) bool.
- When env b's episode ends at step t (``terminated[b]``: a true ending such as a collision, no value beyond it;
  ``truncated[b]``: cut off by a time limit, the episode could have gone on), ``obs[b]`` is that episode's terminal
  observation.
- The NEXT call to ``step`` ignores env b's action and returns the first observation of its new episode with
  ``restarted[b] = True``, reward 0 and terminated = truncated = False. That step carries no learning signal.
- ``terminated[b]`` without the episode ending marks the end of a return alone: a ship that reached her goal and
  sails on toward a new one, where each leg is its own return (``TrainingWatersConfig.returns``). Its ``obs[b]`` is
  the next leg's first observation and the next step is no restart; a recurrent state carries on (the same ship).
- ``info`` holds arrays (B,) for the episodes that ended at this step, NaN elsewhere: ``episode_return``,
  ``episode_length``, ``success`` (1/0) and ``collision`` (1/0). Optionally, each (B, act_dim) in the action box
  with NaN where there is none: ``override``, the command the env applied in place of an action component (such a
  component did not act), and ``teacher``, a command to imitate (a teacher's, e.g. the transit autopilot's).

- ``critic_state(n_ships)`` (optional: a centralised critic needs it) returns (B, ``critic_state_dim(n_ships)``)
  float32 in [-1, 1], each environment's state beyond its observation after the last ``reset`` or ``step``, for the
  value alone (MAPPO); the policy never sees it.

So a learner acting on the terminal observation at step t+1 computes its value naturally (the bootstrap of a
truncation), masks the restarted step out of every loss, and resets a recurrent state before it processes the
observation that a restarted step returned.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from marine_marl.layout import critic_state_dim


class VecEnv(Protocol):
    n_envs: int
    obs_dim: int
    act_dim: int
    obs_low: np.ndarray  # (obs_dim,) finite
    obs_high: np.ndarray
    act_low: np.ndarray  # (act_dim,) finite
    act_high: np.ndarray
    layout: str  # observation/action layout id, recorded in checkpoints

    def reset(self, seed: int) -> np.ndarray: ...

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]: ...


def unit_to_box(u: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The networks act in [-1, 1] per dimension; the env gets the affine image in its box, clipped."""
    return low + (np.clip(u, -1.0, 1.0) + 1.0) * (0.5 * (high - low))


class EpisodeLog:
    """Gathers the episodes that end during an iteration from the step infos."""

    def __init__(self):
        self.clear()

    def clear(self) -> None:
        self.returns, self.success, self.collision = [], [], []

    def add(self, info: dict) -> None:
        ret = info.get("episode_return")
        if ret is None:
            return
        ended = ~np.isnan(ret)
        if ended.any():
            self.returns.append(ret[ended])
            self.success.append(np.asarray(info.get("success", np.full_like(ret, np.nan)))[ended])
            self.collision.append(np.asarray(info.get("collision", np.full_like(ret, np.nan)))[ended])

    def summary(self) -> dict:
        """Episode count and means since the last summary (NaN when no episode ended); starts afresh."""
        n = int(sum(len(r) for r in self.returns))

        def mean(parts):
            return float(np.nanmean(np.concatenate(parts))) if n else float("nan")

        out = {
            "episodes": n,
            "episode_reward_mean": mean(self.returns),
            "success_rate": mean(self.success),
            "collision_rate": mean(self.collision),
        }
        self.clear()
        return out


class PointGoalVecEnv:
    """A 2-D point mass that must reach a goal in the square [-1, 1]^2: a trivial task to check that learning learns.

    The action is a velocity in [-2, 2]^2 (units/s, deliberately not [-1, 1]) applied for 0.05 s. Observation:
    [goal - position, position] and ``pad`` constant zeros (to mimic a wider layout in benchmarks). Reward: 10 x the
    progress towards the goal each step, +1 on arrival (distance < 0.15, terminated, success), -1 on leaving the
    square (terminated, collision); episodes are truncated after ``max_steps``.
    """

    dt, goal_radius = 0.05, 0.15

    def __init__(self, n_envs: int = 16, max_steps: int = 30, pad: int = 0):
        self.n_envs, self.max_steps, self.pad = n_envs, max_steps, pad
        self.obs_dim, self.act_dim = 4 + pad, 2
        self.obs_low = np.r_[-2.0, -2.0, -1.0, -1.0, np.zeros(pad)].astype(np.float32)
        self.obs_high = np.r_[2.0, 2.0, 1.0, 1.0, np.ones(pad)].astype(np.float32)
        self.act_low = np.full(2, -2.0, np.float32)
        self.act_high = np.full(2, 2.0, np.float32)
        self.layout = f"point_goal.v1+{pad}"

    def reset(self, seed: int) -> np.ndarray:
        self.rng = np.random.default_rng(seed)
        self.pos = np.zeros((self.n_envs, 2))
        self.goal = np.zeros((self.n_envs, 2))
        self.t = np.zeros(self.n_envs, int)
        self.ret = np.zeros(self.n_envs)
        self.ended = np.zeros(self.n_envs, bool)
        self._start(np.ones(self.n_envs, bool))
        return self._obs()

    def _start(self, envs: np.ndarray) -> None:
        k = int(envs.sum())
        self.pos[envs] = self.rng.uniform(-0.8, 0.8, (k, 2))
        self.goal[envs] = self.rng.uniform(-0.8, 0.8, (k, 2))
        self.t[envs], self.ret[envs], self.ended[envs] = 0, 0.0, False

    def critic_state(self, n_ships: int) -> np.ndarray:
        """The layout's critic state, for tests of a centralised critic: the episode's elapsed share, then what the
        observation holds again (goal - position, position); zeros fill the rest."""
        out = np.zeros((self.n_envs, critic_state_dim(n_ships)), np.float32)
        out[:, 0] = 2.0 * self.t / self.max_steps - 1.0
        out[:, 1:5] = self._obs()[:, :4] / 2.0
        return out

    def _obs(self) -> np.ndarray:
        return np.concatenate([self.goal - self.pos, self.pos, np.zeros((self.n_envs, self.pad))], 1).astype(np.float32)

    def step(self, actions: np.ndarray):
        restarted = self.ended.copy()
        self._start(restarted)  # next-step autoreset: these envs ignore their action
        live = ~restarted
        before = np.linalg.norm(self.goal - self.pos, axis=1)
        vel = np.clip(np.asarray(actions, np.float64), self.act_low, self.act_high)
        self.pos[live] += vel[live] * self.dt
        self.t[live] += 1
        dist = np.linalg.norm(self.goal - self.pos, axis=1)
        success = live & (dist < self.goal_radius)
        collision = live & ~success & (np.abs(self.pos) > 1.0).any(1)
        terminated = success | collision
        truncated = live & ~terminated & (self.t >= self.max_steps)
        reward = np.where(live, 10.0 * (before - dist) + success - collision, 0.0)
        self.ret += reward
        self.ended = terminated | truncated
        nan = np.full(self.n_envs, np.nan)
        info = {
            "episode_return": np.where(self.ended, self.ret, nan),
            "episode_length": np.where(self.ended, self.t, nan),
            "success": np.where(self.ended, success, nan),
            "collision": np.where(self.ended, collision, nan),
        }
        return self._obs(), reward, terminated, truncated, restarted, info
