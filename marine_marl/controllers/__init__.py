"""Controllers: what drives a ship that the caller does not drive.

A controller is named by a string in scenario files and on the command line. ``policy:PATH`` names a trained checkpoint.
"""

from __future__ import annotations

from pathlib import Path

CONTROLLER_NAMES = ("constant", "waypoints", "colregs", "dwa", "apf", "vo", "external")
POLICY_PREFIX = "policy:"


def controller_problem(spec: str, base_dir: Path | None = None) -> str | None:
    """Why ``spec`` names no usable controller, or None when it does."""
    if spec.startswith(POLICY_PREFIX):
        path = Path(spec[len(POLICY_PREFIX) :])
        if not path.is_absolute() and base_dir is not None and not path.is_file():
            path = base_dir / path
        return None if path.is_file() else f"policy checkpoint not found: {spec[len(POLICY_PREFIX) :]!r}"
    if spec not in CONTROLLER_NAMES:
        return f"unknown controller {spec!r}; known: {', '.join(CONTROLLER_NAMES)}, or policy:PATH"
    return None


def make_controller(name: str, vessels):
    """The scripted controller called ``name`` for ships of the given vessel types, (B, N) array of names."""
    from marine_marl.controllers.apf import Apf
    from marine_marl.controllers.dwa import Dwa
    from marine_marl.controllers.scripted import Colregs, Constant, Waypoints
    from marine_marl.controllers.vo import Vo

    classes = {c.name: c for c in (Constant, Waypoints, Colregs, Dwa, Apf, Vo)}
    if name not in classes:
        raise ValueError(f"{name!r} is not a scripted controller; scripted: {', '.join(classes)}")
    return classes[name](vessels)
