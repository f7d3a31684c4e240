"""The verification experiments of §4.3 (Figs. 9-12): the shipped PPO-GRU in the seven Table 3-6 scenarios with Table 2
weather, each episode's records and figure, and per Table 3 encounter the times and distances the paper narrates."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from marine_marl.env.config import EnvConfig
from marine_marl.evaluation.records import write_episode
from marine_marl.evaluation.runner import Episode, run_episode
from marine_marl.scenario import load_scenario
from marine_marl.sensing.encounter import Compliance

FIGURES = {
    "fig9a": "table3_head_on",
    "fig9b": "table3_crossing_give_way",
    "fig9c": "table3_overtaking",
    "fig9d": "table3_crossing_stand_on",
    "fig10": "table4_nanjing_zhenjiang",
    "fig11": "table5_quanzhou",
    "fig12": "table6_zhanjiang",
}
# §4.3.1: action-area entry (s, nm), first avoiding action (s), clear of the encounter (s); None where not narrated
PAPER = {
    "table3_head_on": (345, 2.94, None, 855),
    "table3_crossing_give_way": (300, 3.2, None, 1485),
    "table3_overtaking": (0, 1.5, None, 1395),
    "table3_crossing_stand_on": (None, None, 655, 910),
}


def encounter_times(ep: Episode, ts: int = 1, course_change_deg: float = 5.0, speed_change_kn: float = 1.0) -> dict:
    """When the TS entered the own ship's action area and how far off it was, when the own ship first took avoiding
    action (its course, as judged (``Episode.course_deg``), ``course_change_deg`` away from that at the entry: with
    this hull a few degrees of rudder already turn it fast; or its commanded speed ``speed_change_kn`` below the
    highest since the entry: the entry may release the speed to the policy (§3.3.2), and a rise is not avoiding
    action) and when it was clear (the TS out of the action area for good: near its edge, where r_a moves with the
    relative speed, it may leave and enter again). Also how far the own ship's course was off the bearing of its goal
    at the entry (deg, + to starboard): the encounter is judged from that course, so an own ship that bore away
    before the entry meets another encounter than the scenario's. Times in s, distances in nm; None when it did not
    happen."""
    inside = ep.compliance[:, 0, ts] != Compliance.NOT_APPLICABLE
    if not inside.any():
        return {"entry_s": None, "entry_nm": None, "first_action_s": None, "clear_s": None, "off_goal_deg": None}
    k0, k1 = int(np.argmax(inside)), len(inside) - int(np.argmax(inside[::-1]))  # first inside, first out for good
    (x, y), (gx, gy) = ep.pos[k0, 0], ep.scenario.ships[0].goal
    course = ep.course_deg[:, 0]
    off_goal = (course[k0] - np.degrees(np.arctan2(gx - x, gy - y)) + 180.0) % 360.0 - 180.0
    turned = np.abs((course[k0:] - course[k0] + 180.0) % 360.0 - 180.0) >= course_change_deg
    speed = ep.command[k0:, 0, 1]
    slowed = np.maximum.accumulate(speed) - speed >= speed_change_kn
    acted = np.flatnonzero(turned | slowed)
    return {
        "entry_s": float(ep.t[k0]),
        "entry_nm": float(ep.range_nm[k0, 0, ts]),
        "first_action_s": float(ep.t[k0 + acted[0]]) if len(acted) else None,
        "clear_s": float(ep.t[k1]) if k1 < len(inside) else None,
        "off_goal_deg": float(off_goal),
    }


def reproduce(
    out_dir,
    policy: str = "policies/ppo_gru.pt",
    scenarios_dir: str | Path = "scenarios",
    seed: int = 0,
    config: EnvConfig | None = None,
) -> dict:
    """Run the seven scenarios with the own ship driven by ``policy`` (in an env of ``config``); write OUT/FIG/
    records, OUT/FIG.png figures and return the Table 3 encounter times beside the paper's."""
    out = Path(out_dir)
    rows = {}
    for fig, name in FIGURES.items():
        ep = run_episode(
            load_scenario(Path(scenarios_dir) / f"{name}.yaml"), {"os": f"policy:{policy}"}, seed=seed, config=config
        )
        metrics = write_episode(ep, out / fig)
        (out / f"{fig}.png").write_bytes((out / fig / "episode.png").read_bytes())
        rows[name] = {
            "figure": fig,
            "outcome": metrics["ships"]["os"]["outcome"],
            "time_s": metrics["ships"]["os"]["time_s"],
        }
        if name in PAPER:
            rows[name].update(encounter_times(ep))
            judged = metrics["ships"]["os"]["ships"]["ts1"].get("encounter") or {}
            rows[name].update(judged_as=judged.get("type"), verdict=judged.get("verdict"))
            rows[name]["paper"] = dict(zip(("entry_s", "entry_nm", "first_action_s", "clear_s"), PAPER[name]))
    return rows


def reproduction_markdown(rows: dict) -> str:
    def cell(v, spec):
        return "—" if v is None else format(v, spec)

    lines = [
        "| encounter | OS outcome | action-area entry (s, nm): ours / paper | first action (s): ours / paper "
        "| clear (s): ours / paper | OS course off its goal at entry (deg) | judged as: verdict |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, r in rows.items():
        if "paper" not in r:
            continue
        p = r["paper"]
        off = None if r["off_goal_deg"] is None else round(r["off_goal_deg"])  # an integer: no "-0"
        lines.append(
            f"| {name.removeprefix('table3_').replace('_', ' ')} | {r['outcome']} | "
            f"{cell(r['entry_s'], '.0f')}, {cell(r['entry_nm'], '.2f')} / {cell(p['entry_s'], '.0f')}, "
            f"{cell(p['entry_nm'], '.2f')} | {cell(r['first_action_s'], '.0f')} / "
            f"{cell(p['first_action_s'], '.0f')} | {cell(r['clear_s'], '.0f')} / "
            f"{cell(p['clear_s'], '.0f')} | {cell(off, '+d')} | "
            f"{(r['judged_as'] or '—').replace('_', ' ')}: {r['verdict'] or '—'} |"
        )
    lines += ["", "| figure | scenario | OS outcome | time (s) |", "|---|---|---|---|"]
    lines += [f"| {r['figure']} | {name} | {r['outcome']} | {r['time_s']:.0f} |" for name, r in rows.items()]
    return "\n".join(lines) + "\n"
