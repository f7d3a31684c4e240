"""Many episodes at once: scenarios stepped together in one World, their ships run by the controllers their roles are
given, and a record per episode (the own ship's outcome, time, closest approach and COLREGs figures, and each ship's
own). Held-out evaluation and the benchmark both stand on this."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from marine_marl.env.config import EnvConfig
from marine_marl.env.world import Outcome, World
from marine_marl.evaluation.judge import Tracks, judge_tracks, sailing, summarise
from marine_marl.scenario import Scenario
from marine_marl.sensing.encounter import Compliance


def run_batch(
    scenarios: Sequence[Scenario], agents: dict[str, str], seed: int = 0, config: EnvConfig | None = None
) -> list[dict]:
    """One episode per scenario, its ships run by the controllers ``agents`` gives their roles (``Scenario.with_roles``:
    ``os``, ``ts``, ``all``), the others by their own. With only the own ship's given, the episode is hers (the TSs
    stop when she ends); with ``ts`` or ``all``, it lasts until every ship has ended, so that each ship's outcome is
    her own.

    Per episode, of the own ship: outcome, time (s), the closest approach to any TS (nm), how many of her encounters
    the COLREGs judge judged and how many kept every rule that applied, and ``step_compliance``, the share of her
    encounter-steps in the action area that the env judged compliant (what the reward saw; None when no TS entered
    it). ``ships``: per ship, her controller, outcome, time and judged encounters, both sides of each encounter
    judged; two scripted TSs that pass through each other (``ts_pass_through``) have no encounter."""
    end = "all" if set(agents) - {"os"} else "own"
    cfg = (config or EnvConfig()).model_copy(update={"episode_end": end})
    scenarios = [sc.with_roles(agents) for sc in scenarios]
    world = World(scenarios, cfg)
    world.reset(seed)
    rows, own = np.arange(world.n_envs), world.own
    min_cpa = np.full(world.n_envs, np.inf)
    compliant = np.zeros(world.n_envs, np.int64)
    judged = np.zeros(world.n_envs, np.int64)
    end_t = np.zeros(world.active.shape)
    frames = [_frame(world)]
    while world.active.any():
        was_active = world.active.copy()
        own_sailing = was_active[rows, own]
        others = was_active & (np.arange(world.n_ships) != own[:, None])  # TSs still sailing (ended ones are gone)
        world.step()
        rng = np.where(others, world.report.range_nm[rows, own], np.inf).min(axis=1)
        min_cpa = np.where(own_sailing, np.minimum(min_cpa, rng), min_cpa)
        comp = world.report.compliance[rows, own]
        compliant += own_sailing * np.sum(comp == Compliance.COMPLIANT, axis=1)
        judged += own_sailing * np.sum((comp == Compliance.COMPLIANT) | (comp == Compliance.VIOLATION), axis=1)
        end_t = np.where(was_active, world.steps[:, None] * world.dt_s, end_t)
        frames.append(_frame(world))
    track = {k: np.stack([f[k] for f in frames]) for k in frames[0]}  # (T+1, B, N, ...)
    records = []
    for b, sc in enumerate(scenarios):
        n = len(sc.ships)
        ids = [s.id for s in sc.ships]
        tracks = Tracks(
            np.arange(len(frames)) * world.dt_s,
            track["pos"][:, b, :n],
            track["course_deg"][:, b, :n],
            track["vel_kn"][:, b, :n],
            sailing(track["active"][:, b, :n]),
            ids,
            sc.collision_distance_nm,
        )
        ghosts = {ids[i] for i in np.flatnonzero(world.pass_through_ts[b, :n])}
        encounters = [e for e in judge_tracks(tracks) if not {e["ship"], e["other"]} <= ghosts]
        ships = []
        for i, ship in enumerate(sc.ships):
            colregs = summarise([e for e in encounters if e["ship"] == ship.id])
            ships.append(
                {
                    "id": ship.id,
                    "role": ship.role,
                    "controller": ship.controller_name,
                    "outcome": Outcome.NAMES[world.outcome[b, i]],
                    "time_s": float(end_t[b, i]),
                    "encounters_judged": colregs["encounters_judged"],
                    "encounters_compliant": colregs["compliant"],
                }
            )
        os_ = ships[int(own[b])]
        records.append(
            {
                "scenario": sc.name,
                "n_ts": n - 1,
                "outcome": os_["outcome"],
                "time_s": os_["time_s"],
                "min_cpa_nm": float(min_cpa[b]) if np.isfinite(min_cpa[b]) else None,
                "encounters_judged": os_["encounters_judged"],
                "encounters_compliant": os_["encounters_compliant"],
                "step_compliance": float(compliant[b] / judged[b]) if judged[b] else None,
                "episode_end": end,
                "ships": ships,
            }
        )
    return records


def fleet_figures(records: list[dict]) -> dict:
    """Over episode records: the share of episodes in which every ship reached her goal (None unless every episode
    ran until each ship's end), the ships that ended in a ship-ship collision, and the share of judged encounters
    that kept every rule, of the TSs and of every ship (both sides of each encounter; None where none was judged).
    Records made before ``ships`` was recorded count for none of it; {} when none has it."""
    recs = [r for r in records if "ships" in r]
    if not recs:
        return {}
    ts = [s for r in recs for s in r["ships"] if s["role"] != "own"]
    every = [s for r in recs for s in r["ships"]]

    def share(ships):
        n = sum(s["encounters_judged"] for s in ships)
        return sum(s["encounters_compliant"] for s in ships) / n if n else None

    full = all(r["episode_end"] == "all" for r in recs)
    return {
        "fleet_success_rate": (
            sum(all(s["outcome"] == "goal" for s in r["ships"]) for r in recs) / len(recs) if full else None
        ),
        "ship_collisions": sum(s["outcome"] == "collision" for s in every),
        "ts_colregs_compliance": share(ts),
        "ts_encounters_judged": sum(s["encounters_judged"] for s in ts),
        "fleet_colregs_compliance": share(every),
        "fleet_encounters_judged": sum(s["encounters_judged"] for s in every),
    }


def _frame(world: World) -> dict:
    """What the COLREGs judge reads of every env after a step."""
    return {
        "pos": world.pos.copy(),
        "course_deg": np.degrees(world.course) % 360.0,
        "vel_kn": world.vel_kn.copy(),
        "active": world.active.copy(),
    }
