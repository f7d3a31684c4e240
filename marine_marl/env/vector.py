"""The learner's views of the batched core, each a ``marine_marl.learning.vec_env.VecEnv`` (Gymnasium's next-step
autoreset, per-episode statistics in ``info`` for the rows whose episode ended this step):

- ``OwnShipVecEnv``: one row per environment, its own ship driven, every other ship scripted.
- ``FleetVecEnv``: one row per ship of every environment, all driven by the caller (one shared policy: parameter
  sharing), each with its own observations, rewards, episode and so recurrent state; an env step is one sample per
  ship that sails.
- With ``learned_share`` below 1, ``FleetVecEnv`` draws at each episode start which ships the policy drives, each
  with that probability and at least one per environment; the others run the ``scripted`` controller and their rows
  wait, as an ended ship's do (a mixed population).
- With ``leg_returns``, an arrival that draws a new goal ends the ship's return (``terminated``) while she sails on:
  the return of a leg is what reaching that goal earns, not what the legs after it would (docs/model.md, "Returns
  per leg").
- With ``EnvConfig.transit_autopilot_learning``, ``info["teacher"]`` (rows, act_dim) gives the transit autopilot's
  rudder for the rows in transit, in the action box's units, NaN elsewhere; with ``steer`` it stood in place of the
  action, and ``info["override"]`` says so.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from marine_marl.controllers import EXTERNAL
from marine_marl.env.config import EnvConfig
from marine_marl.env.hooks import WorldHooks
from marine_marl.env.world import Outcome, World
from marine_marl.scenario import Scenario


class _ShipRows:
    """The learner's rows, each one ship of one environment of the World: ship ``ship[r]`` of env ``env[r]``; their
    spaces, and what a step makes of the World's result for them. A view names its ``episode_end`` and its rows."""

    episode_end: str

    def __init__(
        self,
        scenarios: Sequence[Scenario],
        config: EnvConfig | None = None,
        hooks: WorldHooks | None = None,
        leg_returns: bool = False,
    ):
        cfg = (config or EnvConfig()).model_copy(update={"episode_end": self.episode_end})
        self.world = w = World(self._scenarios(scenarios), cfg, hooks)
        self.env, self.ship = self._ships(w)
        self.leg_returns = leg_returns
        self.n_envs = len(self.env)
        low, high = w.observer.bounds()
        self.obs_low, self.obs_high = low.astype(np.float32), high.astype(np.float32)
        rudder, speed = self._rows(w.max_rudder_deg), self._rows(w.max_speed_kn)
        self.act_low = np.array([-rudder.min(), 0.0], np.float32)
        self.act_high = np.array([rudder.min(), speed.min()], np.float32)
        self.obs_dim, self.act_dim = len(low), 2
        self.layout = w.layout().name
        self._actions = np.zeros((w.n_envs, w.n_ships, 2))
        self._driven = np.zeros((w.n_envs, w.n_ships), bool)

    def _scenarios(self, scenarios: Sequence[Scenario]) -> Sequence[Scenario]:
        return scenarios

    def _ships(self, world: World) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def _rows(self, a: np.ndarray) -> np.ndarray:
        return a[self.env, self.ship]

    def reset(self, seed: int) -> np.ndarray:
        obs = self.world.reset(seed)
        self._return = np.zeros(self.n_envs)
        self._length = np.zeros(self.n_envs, np.int64)
        return self._rows(obs).astype(np.float32)

    def critic_state(self, n_ships: int) -> np.ndarray:
        """(rows, ``critic_state_dim(n_ships)``) float32: each row's state for a centralised critic, after the last
        step (``Observer.critic_state``)."""
        w = self.world
        return self._rows(w.observer.critic_state(w, n_ships)).astype(np.float32)

    def _step(self, actions: np.ndarray, driven: np.ndarray, restarted: np.ndarray):
        """Step the World with ``actions`` for the rows, the ships ``driven`` (B, N) the caller's; ``restarted`` (rows):
        those whose step carries no learning signal (a restart, or a wait after the ship's end)."""
        w = self.world
        self._actions[self.env, self.ship] = actions
        goals = self._rows(w.goals_reached)
        res = w.step(self._actions, driven, autoreset=True)
        reward = np.where(restarted, 0.0, self._rows(res.rewards.total))
        terminated = self._rows(res.terminated) & ~restarted  # a row without signal has no ending either
        truncated = self._rows(res.truncated) & ~restarted
        self._return += reward
        self._length += ~restarted
        ended = terminated | truncated
        info = _episode_info(ended, self._return, self._length, self._rows(w.outcome), self._rows(w.goals_reached))
        self._return[ended] = 0.0
        self._length[ended] = 0
        if self.leg_returns:  # a goal reached and a new one drawn (a restart sets goals_reached to 0)
            terminated = terminated | ((self._rows(w.goals_reached) > goals) & ~restarted)
        if w.transit_teacher is not None:  # the transit autopilot's rudder for the rows in transit
            info["teacher"] = np.full((self.n_envs, self.act_dim), np.nan)
            rudder = self._rows(w.transit_teacher)
            taught = np.isfinite(rudder) & ~restarted
            info["teacher"][taught, 0] = rudder[taught]
            if w.cfg.transit_autopilot_learning == "steer":  # and it stood in place of the action
                info["override"] = info["teacher"]
        obs = self._rows(res.obs).astype(np.float32)
        return obs, reward.astype(np.float32), terminated, truncated & ~terminated, restarted, info


class OwnShipVecEnv(_ShipRows):
    """B environments stepped together; the caller's actions drive each environment's own ship."""

    episode_end = "own"

    def _ships(self, world):
        return np.arange(world.n_envs), world.own

    def step(self, actions: np.ndarray):
        w = self.world
        self._driven[self.env, self.ship] = self._rows(w.active)
        return self._step(actions, self._driven, w.needs_reset.copy())


class FleetVecEnv(_ShipRows):
    """B environments stepped together, every ship driven by the caller: row r is ship ``ship[r]`` of environment
    ``env[r]`` (the real ships only). A ship ends on its own (a collision ends the ships involved, the rest sail on;
    arrival draws a new goal where the hooks say so); its row then waits, flagged ``restarted`` (no learning signal),
    until its environment restarts with every ship ended. With ``learned_share`` < 1, each episode the caller drives
    a drawn share of the ships, the ``scripted`` controller the rest, whose rows wait all episode."""

    episode_end = "all"

    def __init__(self, *args, learned_share: float = 1.0, scripted: str = "constant", **kwargs):
        """``_ShipRows``' arguments, and the mixed population's."""
        self.learned_share, self.scripted = learned_share, scripted
        super().__init__(*args, **kwargs)

    def _scenarios(self, scenarios):
        name = EXTERNAL if self.learned_share >= 1.0 else self.scripted  # external: every ship needs an action
        return [sc.with_controllers({s.id: name for s in sc.ships}) for sc in scenarios]

    def _ships(self, world):
        return np.nonzero(world.real)

    def reset(self, seed: int) -> np.ndarray:
        self._draws = np.random.default_rng(np.random.SeedSequence([seed, 11]))
        self.learned = self.world.real.copy()
        obs = super().reset(seed)
        self._draw(np.ones(self.world.n_envs, bool))
        return obs

    def _draw(self, envs: np.ndarray) -> None:
        """Which ships of the environments ``envs`` (B,) the caller drives in their new episode (``learned``)."""
        if self.learned_share >= 1.0 or not envs.any():
            return
        real = self.world.real[envs]
        pick = (self._draws.random(real.shape) < self.learned_share) & real
        for row in np.flatnonzero(~pick.any(axis=1)):  # an env that teaches nothing would only cost time
            pick[row, self._draws.choice(np.flatnonzero(real[row]))] = True
        self.learned[envs] = pick

    def step(self, actions: np.ndarray):
        w = self.world
        starting = w.needs_reset.copy()  # envs whose new episode this step begins
        out = self._step(actions, self.learned, ~self._rows(w.active & self.learned))
        self._draw(starting)
        return out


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
