"""A small valid scenario file's text, and helpers that load variants of it, for the scenario-file tests."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from marine_marl.errors import ScenarioError
from marine_marl.scenario import load_scenario_text

GOOD = """\
name: t
ships:
  - id: os
    role: own
    start: [0.0, -2.0]
    goal: [0.0, 3.0]
    speed_kn: 14.0
  - id: ts1
    role: target
    start: [0.0, 3.0]
    goal: [0.0, -3.0]
    speed_kn: 7.0
"""


def load(text, base_dir=None):
    return load_scenario_text(textwrap.dedent(text), file="t.yaml", base_dir=base_dir)


def only_error(text, base_dir=None):
    with pytest.raises(ScenarioError) as e:
        load(text, base_dir)
    assert len(e.value.errors) == 1, e.value
    return e.value.errors[0]


def own_ship_and_crossing_ts(os_heading, ts_start, ts_heading):
    """An external own ship at the origin at 14 kn on ``os_heading`` (deg) with her goal 5 nm ahead, and a constant
    TS at 10 kn crossing from ``ts_start`` (nm) on ``ts_heading``."""
    goal = 5.0 * np.array([np.sin(np.radians(os_heading)), np.cos(np.radians(os_heading))])
    ts_goal = np.array(ts_start) + 4.0 * np.array([np.sin(np.radians(ts_heading)), np.cos(np.radians(ts_heading))])
    return load_scenario_text(
        f"name: x\nopen_water_half_width_nm: 6\nships:\n  - {{id: os, role: own, start: [0, 0], goal: {goal.tolist()}, "
        f"heading_deg: {os_heading}, speed_kn: 14, controller: external}}\n  - {{id: ts, role: target, start: "
        f"{list(ts_start)}, goal: {ts_goal.tolist()}, heading_deg: {ts_heading}, speed_kn: 10, "
        "controller: constant}\n"
    )
