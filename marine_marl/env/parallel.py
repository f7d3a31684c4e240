"""The PettingZoo ParallelEnv: a World of one environment with dict plumbing on top.

Every ship is an agent, named by its scenario id. Each step the caller gives actions for the agents it drives; every
other live agent runs its scenario controller (an ``external`` one must be given an action). Agents that end leave
``env.agents``; actions for ended agents are ignored.

- Import: ``marine_marl.parallel_env(scenario, render_mode=None, **env_overrides)``.
- Agents: the scenario's ship ids (``os``, ``ts1``, ...); each ends on its own (goal, collision, grounding, step cap).
- Action space: ``Box([-δ_max, 0], [δ_max, v_max])``, [rudder deg (+ starboard), speed kn], by the ship's vessel type
  (Eq. 17).
- Observation space: ``Box`` of Eq. 14-16, 37 radar lengths (nm) then [δ deg, v kn, ψ error deg, d nm, D]: 42
  numbers; 153 with ``contacts=True`` (per radar line the ship it sees and its relative velocity).
- Rewards: Eq. 23, the sum of Eq. 18-22's terms; the infos give each.
- Infos (``infos=``): ``"numeric"`` (default), flat numbers only, as TorchRL and RLlib want them: ``outcome`` (a
  code, ``Outcome.NAMES[code]`` names it), ``in_action_area`` (TSs in it), ``immediate_danger`` (0/1) and
  ``reward_ending``, ``reward_guided``, ``reward_colregs``, ``reward_domain``, ``reward_path`` (0 at reset).
  ``"full"``: ``outcome`` by name, ``in_action_area``, ``immediate_danger``, ``reward_terms`` (a dict) and
  ``encounters``: each TS in the action area with its encounter type and the step's COLREGs verdict, by name. The
  full per-pair arrays are always ``env.world.report``.
- Seeds: ``reset(seed=s)`` fixes the sea state, the same for the same s. ``reset()`` without one continues a random
  stream (Gymnasium's convention): each draws a new sea state from a stream seeded by the last explicit seed, so
  ``reset(seed=s); reset(); reset()`` is itself reproducible; before any explicit seed the stream is seeded from
  fresh entropy.
- Arguments: ``scenario``, a Scenario or the path of a scenario file; ``render_mode``, ``rgb_array`` or ``human``;
  ``infos``, ``numeric`` or ``full`` (above);
  ``controllers``, ship id -> controller, overriding the scenario's (``external``: the caller drives that ship every
  step, e.g. every ship for multi-agent learning); EnvConfig fields as keyword overrides (``marine-marl config show
  --env`` lists them).

Version history (``metadata["name"]``):

- v1: infos are flat numbers by default (``infos="numeric"``); v0's nested infos are ``infos="full"``.
- v0: the paper's observation and [rudder, speed] actions. Added within v0, each a setting: radar contacts
  (``contacts``), voyage plans (``waypoints_in_sight``), encounters judged by the course
  (``encounter.course_window_s``), the stand-on speed hold (``speed_authority``), the transit autopilot of
  ``policy:PATH`` ships (``transit_autopilot``; a caller-driven ship keeps its rudder), controller settings in
  scenario files.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from marine_marl.env.checks import check_seed
from marine_marl.env.config import env_config
from marine_marl.env.world import Outcome, World
from marine_marl.errors import InputError
from marine_marl.scenario import Scenario, load_scenario
from marine_marl.sensing.encounter import Compliance, Encounter

REWARD_TERMS = ("ending", "guided", "colregs", "domain", "path")
INFOS = ("numeric", "full")
NUMERIC_INFOS = ("outcome", "in_action_area", "immediate_danger", *(f"reward_{k}" for k in REWARD_TERMS))
ENCOUNTER_NAMES = [e.name.lower() for e in Encounter]
COMPLIANCE_NAMES = [c.name.lower() for c in Compliance]


class MarineParallelEnv(ParallelEnv):
    metadata = {"name": "marine_marl_v1", "render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(
        self,
        scenario: Scenario | str | Path,
        render_mode: str | None = None,
        controllers: dict[str, str] | None = None,
        infos: str = "numeric",
        **overrides,
    ):
        if infos not in INFOS:
            raise InputError(f"infos={infos!r}; use one of {', '.join(INFOS)}", key="infos")
        self.infos = infos
        self.scenario = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        if controllers:  # e.g. {"os": "external", "ts1": "external"}: every ship learnable
            self.scenario = self.scenario.with_controllers(controllers)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError(f"render_mode {render_mode!r}; use one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self.config = env_config(**overrides)
        self.world = World([self.scenario], self.config)
        self.possible_agents = [s.id for s in self.scenario.ships]
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        low, high = self.world.observer.bounds()
        self._obs_space = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        self._act_spaces = {
            a: spaces.Box(
                np.array([-self.world.max_rudder_deg[0, i], 0.0], np.float32),
                np.array([self.world.max_rudder_deg[0, i], self.world.max_speed_kn[0, i]], np.float32),
                dtype=np.float32,
            )
            for a, i in self._index.items()
        }
        self.agents: list[str] = []
        self._renderer = None
        self._seeds = None  # the stream of the seeds of reset() without one (a Generator), made on first need
        self._started = False

    def observation_space(self, agent):  # one object for every call and agent, as PettingZoo's tests want
        return self._obs_space

    def action_space(self, agent):
        try:
            return self._act_spaces[agent]
        except (KeyError, TypeError):  # TypeError: an unhashable name
            raise InputError(f"unknown agent {agent!r}; agents are {self.possible_agents}") from None

    def reset(self, seed=None, options=None):
        if seed is not None:
            seed = check_seed(seed)
            self._seeds = np.random.default_rng(seed)
        else:
            if self._seeds is None:
                self._seeds = np.random.default_rng()
            seed = int(self._seeds.integers(2**63))
        obs = self.world.reset(seed)[0].astype(np.float32)
        self.agents = list(self.possible_agents)
        self._started = True
        return {a: obs[i] for a, i in self._index.items()}, self._infos(self.agents)

    def step(self, actions):
        w = self.world
        if not self._started:
            raise InputError("step() before reset(): reset the environment first")
        if not isinstance(actions, Mapping):
            raise InputError(
                f"must be a dict of agent -> [rudder_deg, speed_kn], got {type(actions).__name__}",
                key="actions",
            )
        if not self.agents:  # after the last agent ended, a step changes nothing
            return {}, {}, {}, {}, {}
        unknown = actions.keys() - self._index.keys()
        if unknown:
            raise InputError(f"unknown agent(s) {sorted(unknown, key=repr)}; agents are {self.possible_agents}")
        a = np.zeros((1, w.n_ships, 2))
        driven = np.zeros((1, w.n_ships), bool)
        for agent in self.agents:
            if agent in actions:
                a[0, self._index[agent]], driven[0, self._index[agent]] = _action(agent, actions[agent]), True
        res = w.step(a, driven)
        live, idx = list(self.agents), self._index
        obs = res.obs[0].astype(np.float32)
        total, term, trunc = res.rewards.total[0].tolist(), res.terminated[0].tolist(), res.truncated[0].tolist()
        out = (
            {ag: obs[idx[ag]] for ag in live},
            {ag: total[idx[ag]] for ag in live},
            {ag: term[idx[ag]] for ag in live},
            {ag: trunc[idx[ag]] for ag in live},
            self._infos(live, res.rewards),
        )
        ended = res.ended[0].tolist()
        self.agents = [ag for ag in live if not ended[idx[ag]]]
        if self.render_mode == "human":
            self.render()
        return out

    def _infos(self, agents, rewards=None) -> dict:
        """Per agent: the infos of ``self.infos`` (the doc card). Numeric ones are built from lists, not arrays: a
        step of a few ships is mostly this plumbing."""
        w, rep = self.world, self.world.report
        outcome, n_area, danger = w.outcome[0].tolist(), rep.n_in_action_area[0].tolist(), rep.in_danger[0].tolist()
        n = len(self.possible_agents)
        terms = [getattr(rewards, k)[0].tolist() if rewards is not None else [0.0] * n for k in REWARD_TERMS]
        idx = self._index
        if self.infos == "numeric":
            rows = list(zip(outcome, n_area, map(int, danger), *terms))  # per ship, in NUMERIC_INFOS order
            return {ag: dict(zip(NUMERIC_INFOS, rows[idx[ag]])) for ag in agents}
        enc, comp, in_area = (
            w.enc_state.encounter[0].tolist(),
            rep.compliance[0].tolist(),
            rep.in_action_area[0].tolist(),
        )
        infos = {}
        for agent in agents:
            i = idx[agent]
            infos[agent] = {
                "outcome": Outcome.NAMES[outcome[i]],
                "in_action_area": n_area[i],
                "immediate_danger": danger[i],
                "reward_terms": {k: t[i] for k, t in zip(REWARD_TERMS, terms)},
                "encounters": {
                    w.ids[0][j]: {"encounter": ENCOUNTER_NAMES[enc[i][j]], "compliance": COMPLIANCE_NAMES[comp[i][j]]}
                    for j, inside in enumerate(in_area[i])
                    if inside
                },
            }
        return infos

    def render(self, mode: str | None = None):
        """The frame of ``render_mode``; ``mode``, which wrappers such as RLlib's pass, must be that mode if given."""
        if mode is not None and mode != self.render_mode:
            raise InputError(f"render({mode!r}) on an env made with render_mode={self.render_mode!r}")
        if self.render_mode is None:
            return None
        from marine_marl.viz.render import Renderer

        if self._renderer is None:
            self._renderer = Renderer(self.scenario, self.world, human=self.render_mode == "human")
        return self._renderer.draw()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _action(agent: str, action) -> np.ndarray:
    """An agent's action as 2 float64s; InputError naming the agent for anything but 2 real numbers (non-finite ones
    are the World's to refuse)."""
    if isinstance(action, np.ndarray) and action.shape == (2,) and action.dtype.kind in "iuf":
        return action  # the common case, spared the checks below
    try:
        act = np.asarray(action)
    except (ValueError, TypeError):  # ragged nesting
        act = None
    if act is None or act.dtype.kind not in "biuf" or act.size != 2:
        shown = repr(action)
        shown = shown if len(shown) <= 80 else shown[:77] + "..."
        raise InputError(f"must be [rudder_deg, speed_kn], 2 numbers, got {shown}", key=f"actions[{agent!r}]")
    return act.astype(np.float64).reshape(-1)


def parallel_env(
    scenario: Scenario | str | Path,
    render_mode: str | None = None,
    controllers: dict[str, str] | None = None,
    infos: str = "numeric",
    **overrides,
) -> MarineParallelEnv:
    """A PettingZoo ParallelEnv of ``scenario`` (a Scenario or a path); ``controllers`` ship id -> controller overrides
    (``external``: the caller drives it every step); ``infos`` ``numeric`` or ``full`` (the doc card); ``overrides``
    are EnvConfig fields."""
    return MarineParallelEnv(scenario, render_mode=render_mode, controllers=controllers, infos=infos, **overrides)
