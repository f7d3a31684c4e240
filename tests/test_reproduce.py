"""The §4.3 reproduction: encounter times read off an episode, and the table beside the paper's."""

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from marine_marl.evaluation.reproduce import PAPER, encounter_times, reproduction_markdown
from marine_marl.evaluation.runner import run_episode
from marine_marl.scenario import load_scenario
from marine_marl.sensing.encounter import Compliance

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


def test_head_on_times_of_the_rule_based_os():
    ep = run_episode(load_scenario(SCENARIOS / "table3_head_on.yaml"))
    times = encounter_times(ep)
    # Eq. 2 with D_f = 1 nm puts the entry at 355 s, 2.86 nm (docs/model.md); the colregs OS turns at once
    assert times["entry_s"] == 355.0
    assert times["entry_nm"] == pytest.approx(2.86, abs=0.01)
    assert times["entry_s"] <= times["first_action_s"] <= times["entry_s"] + 10.0
    assert times["clear_s"] > times["first_action_s"]
    # the colregs OS holds its course for the goal (0.16, 3.83) from (0, -2) until the entry: 1.57 deg to starboard
    x, y = ep.pos[int(times["entry_s"] / 5.0), 0]
    assert times["off_goal_deg"] == pytest.approx(
        ep.course_deg[int(times["entry_s"] / 5.0), 0] - np.degrees(np.arctan2(0.16 - x, 3.83 - y)), abs=1e-9
    )
    assert abs(times["off_goal_deg"]) < 1.0


def test_first_action_is_a_turn_or_a_slowing_not_the_speed_release():
    t = np.arange(8) * 5.0
    compliance = np.full((8, 2, 2), Compliance.NOT_APPLICABLE)
    compliance[2:7, 0, 1] = Compliance.COMPLIANT  # the TS inside from 10 s to 30 s
    speed = np.array([14.0, 14.0, 14.0, 20.0, 20.0, 18.5, 18.5, 18.5])  # released at entry, slowed at 25 s
    ep = SimpleNamespace(
        t=t,
        compliance=compliance,
        range_nm=np.full((8, 2, 2), 2.5),
        course_deg=np.zeros((8, 2)),
        command=np.stack([np.zeros(8), speed], -1)[:, None],
        pos=np.zeros((8, 2, 2)),
        scenario=SimpleNamespace(ships=[SimpleNamespace(goal=(1.0, 1.0))]),
    )
    assert encounter_times(ep) == {
        "entry_s": 10.0,
        "entry_nm": 2.5,
        "first_action_s": 25.0,
        "clear_s": 35.0,
        "off_goal_deg": -45.0,
    }  # heading north, the goal to the north-east
    ep.command[5:, 0, 1] = 20.0  # the rise alone
    assert encounter_times(ep)["first_action_s"] is None
    ep.course_deg[4:, 0] = -6.0  # a turn to port of 6 degrees
    assert encounter_times(ep)["first_action_s"] == 20.0
    ep.compliance[4, 0, 1] = Compliance.NOT_APPLICABLE  # out for a step at the action area's edge, then in again
    assert encounter_times(ep)["clear_s"] == 35.0


def test_reproduction_table_has_ours_beside_the_papers():
    rows = {
        "table3_head_on": {
            "figure": "fig9a",
            "outcome": "goal",
            "time_s": 900.0,
            "entry_s": 355.0,
            "entry_nm": 2.86,
            "first_action_s": 360.0,
            "clear_s": 800.0,
            "off_goal_deg": 8.4,
            "judged_as": "crossing_stand_on",
            "verdict": "violation",
            "paper": dict(zip(("entry_s", "entry_nm", "first_action_s", "clear_s"), PAPER["table3_head_on"])),
        }
    }
    md = reproduction_markdown(rows)
    assert "| head on | goal | 355, 2.86 / 345, 2.94 | 360 / — | 800 / 855 | +8 | crossing stand on: violation |" in md
    rows["table3_head_on"]["off_goal_deg"] = -0.3  # rounds to no sign; and no entry at all gives a dash
    assert "| 800 / 855 | +0 |" in reproduction_markdown(rows)
    rows["table3_head_on"].update(off_goal_deg=None, judged_as=None, verdict=None)
    assert "| 800 / 855 | — | —: — |" in reproduction_markdown(rows)
