"""Controllers: what drives a ship that the caller does not drive. The registry of their names is here alone.

A controller is named by a string in scenario files and on the command line: a scripted one by its name, or
``policy:PATH`` for a trained checkpoint; ``external`` marks a ship that the caller must drive every step.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from marine_marl.controllers.apf import Apf
from marine_marl.controllers.base import Controller
from marine_marl.controllers.dwa import Dwa
from marine_marl.controllers.scripted import Colregs, Constant, Waypoints
from marine_marl.controllers.vo import Vo

SCRIPTED = {c.name: c for c in (Constant, Waypoints, Colregs, Dwa, Apf, Vo)}
EXTERNAL = "external"
CONTROLLER_NAMES = (*SCRIPTED, EXTERNAL)
POLICY_PREFIX = "policy:"


def policy_path(spec: str, base_dir: Path | None = None) -> Path:
    """The checkpoint file of ``policy:PATH``: PATH as given if it is a file, else relative to ``base_dir`` (the
    scenario file's folder)."""
    path = Path(spec[len(POLICY_PREFIX) :])
    if not path.is_absolute() and base_dir is not None and not path.is_file():
        path = base_dir / path
    return path


def controller_problem(spec: str, base_dir: Path | None = None) -> str | None:
    """Why ``spec`` names no usable controller, or None when it does."""
    if spec.startswith(POLICY_PREFIX):
        if policy_path(spec, base_dir).is_file():
            return None
        return f"policy checkpoint not found: {spec[len(POLICY_PREFIX) :]!r}"
    if spec not in CONTROLLER_NAMES:
        return f"unknown controller {spec!r}; known: {', '.join(CONTROLLER_NAMES)}, or policy:PATH"
    return None


def make_controller(spec: str, vessels, layout_for: Callable | None = None, base_dir: Path | None = None) -> Controller:
    """The controller named ``spec`` for ships of the given vessel types, a (B, N) array of names. A policy's
    checkpoint must fit ``layout_for(layout_name)``, the environment's layout of the kind the checkpoint names."""
    if spec.startswith(POLICY_PREFIX):
        from marine_marl.controllers.policy import PolicyController  # torch loads only when a policy drives

        return PolicyController(policy_path(spec, base_dir), layout_for)
    if spec not in SCRIPTED:
        raise ValueError(f"{spec!r} is not a scripted controller; scripted: {', '.join(SCRIPTED)}")
    return SCRIPTED[spec](vessels)
