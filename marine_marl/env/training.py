"""The training environment of §4.2 (Fig. 7): many generated restricted waters stepped together, the own ship
learning, target ships scripted, a new random goal on each arrival, collisions ending the episode, 1000 steps.
With ``ts_arrival_s`` the TSs are traffic that keeps coming all episode long instead of meeting the OS on its first
route only (docs/model.md, "Traffic"). With ``new_ships`` every episode starts from a fresh placement of the ships in
the env's waters (docs/model.md, "Episode starts").

Every environment of the batch holds its own waters (seed ``seed * n_envs + b`` of the "train" purpose, never the
evaluation waters) and its own number of TSs, drawn from ``ts_counts``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from marine_marl.env.config import EnvConfig
from marine_marl.env.hooks import WorldHooks
from marine_marl.env.vector import FleetVecEnv, OwnShipVecEnv
from marine_marl.errors import InputError
from marine_marl.geo.chart import Chart
from marine_marl.scenario import Scenario
from marine_marl.scenario.generate import (
    GenerationError,
    GeneratorConfig,
    GoalConfig,
    generate_scenario,
    meet_again,
    place_ships,
    sample_goal,
    scenario_in,
)


class TrainingWatersConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    n_envs: int = Field(256, ge=1, description="Environments stepped together.")
    ts_counts: tuple[int, ...] = Field((1, 2, 3, 4, 5, 6), min_length=1, description="TS counts, drawn per env.")
    goal: GoalConfig = Field(default_factory=GoalConfig, description="Scope of the new goals (§4.2).")
    generator: GeneratorConfig = Field(
        default_factory=GeneratorConfig, description="The generated waters and ships of each environment (§4.2)."
    )
    env: EnvConfig = Field(default_factory=EnvConfig, description="The environment settings (an --env file's).")
    ts_arrival_s: float | None = Field(
        None,
        gt=0.0,
        description="None: the TSs are the generator's, placed once "
        "to meet the OS on its first route (§4.2). A time (s): the TSs are traffic "
        "that comes and goes (``WorldHooks.ts_placer``), each offstage TS entering after "
        "this long on average, on a collision course with the OS's present motion "
        "(``meet_again``), and leaving once its encounter is over.",
    )
    chart_share: float = Field(
        0.0,
        ge=0.0,
        le=1.0,
        description="Share of the environments whose waters are "
        "windows of real shoreline from ``chart_waters`` (each env draws one) instead of "
        'generated waters (docs/model.md, "Chart-derived training waters").',
    )
    chart_waters: str = Field(
        "maps/training",
        description="Folder of the chart-derived training windows "
        "(``index.json`` and a GeoJSON per window; ``maps/build_benchmark_waters.py "
        "--training``), relative to the working directory.",
    )
    open_share: float = Field(
        0.0,
        ge=0.0,
        le=1.0,
        description="Share of the environments (each drawn with this "
        "probability) whose waters are open water, the generator's box with no land, as in "
        'the Table 3 encounters (docs/model.md, "Open-water training waters").',
    )
    agents: Literal["own", "all"] = Field(
        "own",
        description="Which ships learn: 'own', the own ship of each env among scripted TSs (the paper's setting); "
        "'all', every ship, driven by one shared policy (parameter sharing), each with its own observations, rewards "
        "and recurrent state, an env step giving one sample per ship that sails (``FleetVecEnv``).",
    )
    learned_share: float = Field(
        1.0,
        gt=0.0,
        le=1.0,
        description="With agents 'all': the share of ships the policy drives, drawn per ship at each episode start, at "
        "least one per environment (a mixed population); the others run ``scripted``.",
    )
    scripted: Literal["constant", "colregs"] = Field(
        "constant", description="With learned_share below 1: the controller of the ships the policy does not drive."
    )
    returns: Literal["episode", "leg"] = Field(
        "episode",
        description="What a return spans: 'episode', the whole 1000 steps, an arrival drawing a new goal and the "
        "value carried across it; 'leg', each goal's own, an arrival ending the ship's return while she sails on, so "
        'that the legs after a goal pay nothing for reaching it sooner (docs/model.md, "Returns per leg").',
    )
    new_ships: bool = Field(
        False,
        description="Each episode starts from a fresh placement of the OS and its TSs "
        "in the env's waters (``place_ships``, drawn from the env's stream), instead of the "
        'same start, goal and TSs every episode (docs/model.md, "Episode starts").',
    )

    @model_validator(mode="after")
    def _fleet_has_no_traffic(self):
        if self.agents == "all" and self.ts_arrival_s is not None:
            raise ValueError("agents 'all' learns every ship, so there is no scripted traffic: leave ts_arrival_s out")
        if self.agents == "own" and self.learned_share < 1.0:
            raise ValueError("learned_share draws the learned ships among every ship: it needs agents 'all'")
        return self


def training_env(cfg: TrainingWatersConfig, seed: int) -> OwnShipVecEnv | FleetVecEnv:
    rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
    counts = rng.choice(cfg.ts_counts, cfg.n_envs)
    on_chart, windows, read = np.zeros(cfg.n_envs, bool), [], {}
    if cfg.chart_share > 0.0:  # some envs on real shoreline instead: a window each, ships in the "train" seed space
        windows = _chart_windows(cfg.chart_waters)
        pick = rng.integers(len(windows), size=cfg.n_envs)
        on_chart = rng.random(cfg.n_envs) < cfg.chart_share
    on_open = np.zeros(cfg.n_envs, bool)
    if cfg.open_share > 0.0:  # drawn after the rest, so that other settings keep their draws
        on_open = ~on_chart & (rng.random(cfg.n_envs) < cfg.open_share)
        open_water = Chart.open_water(cfg.generator.waters.side_nm / 2.0, cfg.generator.waters.origin)  # one, shared
    scenarios = []
    for b, n in enumerate(counts):
        if on_open[b]:
            chart, origin = open_water, cfg.generator.waters.origin
        elif on_chart[b]:
            path, origin = windows[pick[b]]
            if path not in read:  # a window's chart is read once and shared by its envs
                read[path] = Chart.from_geojson(path, origin)
            chart = read[path]
        else:
            scenarios.append(generate_scenario(seed * cfg.n_envs + b, int(n), "train", cfg.generator))
            continue
        scenarios.append(scenario_in(chart, origin, seed * cfg.n_envs + b, int(n), "train", cfg.generator))
    rows = (scenarios, cfg.env, training_hooks(cfg, scenarios, counts), cfg.returns == "leg")
    if cfg.agents == "all":
        return FleetVecEnv(*rows, learned_share=cfg.learned_share, scripted=cfg.scripted)
    return OwnShipVecEnv(*rows)


def training_hooks(cfg: TrainingWatersConfig, scenarios: list[Scenario], counts: np.ndarray) -> WorldHooks:
    """The training waters' protocol: a new goal on each arrival (``goal``), with ``ts_arrival_s`` TSs that come
    and go, with ``new_ships`` a fresh placement of env b's ``counts[b]`` TSs and its OS at every episode start."""
    charts = [sc.chart() for sc in scenarios]
    ts_placer = ship_placer = None
    if cfg.ts_arrival_s is not None:
        enter_p = scenarios[0].dt_s / cfg.ts_arrival_s  # per step: arrivals a Poisson process of mean ts_arrival_s

        def ts_placer(b, i, w):
            if w.rng[b].random() >= enter_p:
                return None
            own = w.own[b]
            return meet_again(
                charts[b],
                w.rng[b],
                w.pos[b, own],
                w.heading[b, own],
                w.d_goal[b, own],
                _traffic(w, b, i),
                cfg.generator,
            )

    if cfg.new_ships:

        def ship_placer(b, w):
            try:
                return place_ships(
                    charts[b], int(w.rng[b].integers(2**31)), int(counts[b]), "train", cfg.generator
                ).ships
            except GenerationError:  # rare: keep the placement the env had
                return None

    return WorldHooks(
        goal_sampler=lambda b, i, pos, rng: sample_goal(charts[b], pos, rng, cfg.goal),
        ts_placer=ts_placer,
        ship_placer=ship_placer,
    )


def _chart_windows(folder: str) -> list[tuple[Path, tuple[float, float]]]:
    """The windows listed in ``folder/index.json``: (chart file, origin (lat, lon))."""
    index = Path(folder) / "index.json"
    try:
        waters = json.loads(index.read_text())["waters"]
        return [(Path(folder) / f"{w['name']}.geojson", (w["origin"]["lat"], w["origin"]["lon"])) for w in waters]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise InputError(
            f"cannot read the chart-derived training windows: {e}", file=str(index), key="waters.chart_waters"
        ) from None


def _traffic(w, b: int, i: int) -> list:
    """The other active ships of env b but i: [(position nm, velocity nm/h)], for ``meet_again``."""
    return [(w.pos[b, j], w.vel_kn[b, j]) for j in np.flatnonzero(w.active[b]) if j != i]
