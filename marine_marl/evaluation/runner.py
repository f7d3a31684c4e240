"""Run one episode of a scenario and record it: trajectory, per-ship metrics, COLREGs verdicts.

The runner drives the World directly (a batch of one): every ship runs the controller its scenario names, or the one
given in ``agents`` ({ship id: controller}).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from marine_marl.controllers import EXTERNAL
from marine_marl.env.config import EnvConfig
from marine_marl.env.world import Outcome, World
from marine_marl.errors import InputError
from marine_marl.scenario import Scenario
from marine_marl.sensing.encounter import Compliance, Encounter


@dataclass
class Episode:
    """What one episode recorded; arrays are (T + 1, N, ...) from the start, ships in scenario order."""

    scenario: Scenario
    ids: list[str]
    t: np.ndarray  # (T+1,) s
    pos: np.ndarray  # (T+1, N, 2) nm
    heading_deg: np.ndarray  # (T+1, N) compass
    course_deg: np.ndarray  # (T+1, N) compass: the course the encounters were judged by (``World.course``)
    speed_kn: np.ndarray  # (T+1, N) over ground
    rudder_deg: np.ndarray  # (T+1, N) actual rudder angle
    command: np.ndarray  # (T+1, N, 2) commanded [rudder deg, speed kn] in force after each step
    on_autopilot: np.ndarray  # (T+1, N) bool: that rudder command was the transit autopilot's
    active: np.ndarray  # (T+1, N) bool: still sailing at that time
    land_nm: np.ndarray  # (T+1, N) distance to land (exact, chart geometry)
    range_nm: np.ndarray  # (T+1, N, N) distance between ships
    encounter: np.ndarray  # (T+1, N, N) int8 Encounter held
    compliance: np.ndarray  # (T+1, N, N) int8 Compliance
    danger: np.ndarray  # (T+1, N, N) bool: TS inside the observer's domain
    outcome: list[str]
    rewards: dict[str, np.ndarray] = field(default_factory=dict)  # term -> (T, N)


def run_episode(
    scenario: Scenario,
    agents: dict[str, str] | None = None,
    seed: int = 0,
    config: EnvConfig | None = None,
    progress=None,
) -> Episode:
    """Run ``scenario`` to its end (every ship ended, or the step cap). ``progress`` is called with each step."""
    scenario = scenario.with_controllers(agents or {}, key="--agent")
    if any(s.controller_name == EXTERNAL for s in scenario.ships):
        raise InputError("the runner drives every ship; give 'external' ships a controller with --agent ID=NAME")
    world = World([scenario], config)
    world.reset(seed)
    chart = world.charts[0]
    frames = [_frame(world, chart)]
    rewards = []
    for _ in range(scenario.max_steps):
        res = world.step()
        rewards.append(
            {k: getattr(res.rewards, k)[0].copy() for k in ("ending", "guided", "colregs", "domain", "path", "total")}
        )
        frames.append(_frame(world, chart))
        if progress is not None:
            progress(1)
        if not world.active.any():
            break
    stack = {k: np.stack([f[k] for f in frames]) for k in frames[0]}
    n = len(scenario.ships)
    return Episode(
        scenario=scenario,
        ids=[s.id for s in scenario.ships],
        t=np.arange(len(frames)) * scenario.dt_s,
        **stack,  # the frame's keys are the Episode's per-step fields
        outcome=[Outcome.NAMES[o] for o in world.outcome[0, :n]],
        rewards={k: np.stack([r[k] for r in rewards]) for k in rewards[0]} if rewards else {},
    )


def _frame(world: World, chart) -> dict:
    n = len(world.ids[0])
    pos = world.pos[0, :n].copy()
    return {
        "pos": pos,
        "heading_deg": np.degrees(world.heading[0, :n]) % 360.0,
        "course_deg": np.degrees(world.course[0, :n]) % 360.0,
        "speed_kn": world.sog_kn[0, :n].copy(),
        "rudder_deg": np.degrees(world.state.delta[0, :n]),
        "command": world.command[0, :n].copy(),
        "on_autopilot": world.on_autopilot[0, :n].copy(),
        "active": world.active[0, :n].copy(),
        "land_nm": chart.distance_to_land(pos[:, 0], pos[:, 1]),
        "range_nm": world.report.range_nm[0, :n, :n].copy(),
        "encounter": world.enc_state.encounter[0, :n, :n].copy(),
        "compliance": world.report.compliance[0, :n, :n].copy(),
        "danger": world.report.immediate_danger[0, :n, :n].copy(),
    }


def episode_metrics(ep: Episode, verdict_share: float = 0.8) -> dict:
    """Per ship: outcome, time, path length, closest approaches, time steered by the transit autopilot, time each other
    ship spent inside this ship's domain and this ship inside the other's, and per TS met: the encounter (as judged when
    it entered the action area), when and where, and the COLREGs verdict: ``compliant`` when at least ``verdict_share``
    of the judged steps complied (docs/model.md, "COLREGs judgement"), ``not_judged`` when immediate danger covered the
    whole encounter."""
    dt = ep.scenario.dt_s
    out = {"scenario": ep.scenario.name, "dt_s": dt, "steps": len(ep.t) - 1, "ships": {}}
    for i, sid in enumerate(ep.ids):
        alive = np.r_[True, ep.active[:-1, i]]  # a ship's last frame is the one where it ended
        steps = np.flatnonzero(alive)
        path = np.sum(np.linalg.norm(np.diff(ep.pos[steps, i], axis=0), axis=-1)) if len(steps) > 1 else 0.0
        ship = {
            "role": ep.scenario.ships[i].role,
            "controller": ep.scenario.ships[i].controller,
            "outcome": ep.outcome[i],
            "time_s": float(ep.t[steps[-1]]),
            "path_length_nm": float(path),
            "min_distance_to_land_nm": float(ep.land_nm[steps, i].min()),
            "autopilot_s": float(ep.on_autopilot[steps[1:], i].sum() * dt),
            "ships": {},
        }
        for j, other in enumerate(ep.ids):
            if j == i:
                continue
            both = steps[np.r_[True, ep.active[:-1, j]][steps]]
            rng = ep.range_nm[both, i, j]
            k = int(np.argmin(rng)) if len(rng) else 0
            rec = {
                "min_distance_nm": float(rng.min()) if len(rng) else None,
                "cpa_time_s": float(ep.t[both[k]]) if len(rng) else None,
                "time_in_own_domain_s": float(ep.danger[both, i, j].sum() * dt),  # it inside this ship's
                "time_in_its_domain_s": float(ep.danger[both, j, i].sum() * dt),
            }  # this ship inside its
            judged = ep.compliance[both, i, j]
            met = np.flatnonzero(judged != Compliance.NOT_APPLICABLE)
            if len(met):
                first = both[met[0]]
                ok = int(np.sum(judged == Compliance.COMPLIANT))
                bad = int(np.sum(judged == Compliance.VIOLATION))
                rec["encounter"] = {
                    "type": Encounter(int(ep.encounter[first, i, j])).name.lower(),
                    "entered_action_area_s": float(ep.t[first]),
                    "range_at_entry_nm": float(ep.range_nm[first, i, j]),
                    "steps_compliant": ok,
                    "steps_violating": bad,
                    "steps_immediate_danger": int(np.sum(judged == Compliance.IMMEDIATE_DANGER)),
                    "verdict": "not_judged"
                    if ok + bad == 0
                    else ("compliant" if ok / (ok + bad) >= verdict_share else "violation"),
                }
            ship["ships"][other] = rec
        if ep.rewards:
            ship["reward"] = {k: float(v[:, i].sum()) for k, v in ep.rewards.items()}
        out["ships"][sid] = ship
    return out
