"""Many episodes at once: scenarios stepped together in one World, the own ship of each run by one controller, and a
record per episode (outcome, time, closest approach, COLREGs compliance). Held-out evaluation and the benchmark both
stand on this."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from marine_marl.env.config import EnvConfig
from marine_marl.env.world import Outcome, World
from marine_marl.scenario import Scenario
from marine_marl.sensing.encounter import Compliance


def run_batch(
    scenarios: Sequence[Scenario], controller: str, seed: int = 0, config: EnvConfig | None = None
) -> list[dict]:
    """One episode per scenario, the own ship ("os") run by ``controller``, every TS by its own controller; the
    episode is the own ship's. Per episode: outcome, time (s), the closest approach to any TS (nm), and the share of
    the own ship's judged encounter-steps that complied (None when it met no TS in its action area)."""
    cfg = (config or EnvConfig()).model_copy(update={"episode_end": "own"})
    world = World([sc.with_controllers({"os": controller}, key="--agent") for sc in scenarios], cfg)
    world.reset(seed)
    rows, own = np.arange(world.n_envs), world.own
    min_cpa = np.full(world.n_envs, np.inf)
    compliant = np.zeros(world.n_envs, np.int64)
    judged = np.zeros(world.n_envs, np.int64)
    end_t = np.zeros(world.n_envs)
    while world.active[rows, own].any():
        sailing = world.active[rows, own].copy()
        others = world.active & (np.arange(world.n_ships) != own[:, None])  # TSs still sailing (ended ones are gone)
        world.step()
        rng = np.where(others, world.report.range_nm[rows, own], np.inf).min(axis=1)
        min_cpa = np.where(sailing, np.minimum(min_cpa, rng), min_cpa)
        comp = world.report.compliance[rows, own]
        compliant += sailing * np.sum(comp == Compliance.COMPLIANT, axis=1)
        judged += sailing * np.sum((comp == Compliance.COMPLIANT) | (comp == Compliance.VIOLATION), axis=1)
        end_t = np.where(sailing, world.steps * world.dt_s, end_t)
    outcome = world.outcome[rows, own]
    return [
        {
            "scenario": sc.name,
            "n_ts": len(sc.ships) - 1,
            "outcome": Outcome.NAMES[outcome[b]],
            "time_s": float(end_t[b]),
            "min_cpa_nm": float(min_cpa[b]) if np.isfinite(min_cpa[b]) else None,
            "colregs_compliance": float(compliant[b] / judged[b]) if judged[b] else None,
        }
        for b, sc in enumerate(scenarios)
    ]
