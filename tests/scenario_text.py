"""A small valid scenario file's text, and helpers that load variants of it, for the scenario-file tests."""

from __future__ import annotations

import textwrap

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
