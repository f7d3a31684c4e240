"""Controllers: what drives a ship that the caller does not drive. The registry of their names is here alone.

A controller is named by a string in scenario files and on the command line: a scripted one by its name, or
``policy:PATH`` for a trained checkpoint; ``external`` marks a ship that the caller must drive every step. A scripted
one takes settings (``controller: {name: dwa, horizon_s: 90, autopilot: {lambda_: 0.4}}`` in a scenario file): the
fields of its own config at the top, the other configs its constructor takes by their parameter names.
"""

from __future__ import annotations

import io
import json
import pickletools
import typing
import zipfile
import zlib
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ValidationError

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


def absolute_spec(spec: str, root: Path) -> str:
    """``spec`` with a relative ``policy:PATH`` made absolute from ``root``: for a worker, whose working directory is
    its own."""
    if spec.startswith(POLICY_PREFIX) and not Path(spec[len(POLICY_PREFIX) :]).is_absolute():
        return POLICY_PREFIX + str(Path(root).absolute() / spec[len(POLICY_PREFIX) :])
    return spec


class SettingsError(ValueError):
    """A bad controller setting: ``problem`` and ``path``, the key path within the settings."""

    def __init__(self, problem: str, path: tuple = ()):
        super().__init__(problem)
        self.problem, self.path = problem, path


def settings_models(name: str) -> list[tuple[str, type[BaseModel]]]:
    """(constructor parameter, config model) of the scripted controller ``name``, its own config first: that one's
    fields stand at the top of its settings, the others' under their parameter's name."""
    hints = typing.get_type_hints(SCRIPTED[name].__init__)
    return [(p, model) for p, model in hints.items() if p not in ("vessels", "return")]


def controller_kwargs(name: str, settings: dict) -> dict[str, BaseModel]:
    """The constructor's config arguments for ``settings``; SettingsError for an unknown key or a bad value."""
    (own_param, own), *others = settings_models(name)
    nested = dict(others)
    unknown = [k for k in settings if k not in own.model_fields and k not in nested]
    if unknown:
        known = ", ".join([*own.model_fields, *nested])
        raise SettingsError(f"unknown setting of {name}; known: {known}", (unknown[0],))
    groups = {p: settings[p] for p in nested if p in settings}
    top = {k: v for k, v in settings.items() if k not in nested}
    if top:
        groups[own_param] = top
    kwargs = {}
    for p, values in groups.items():
        model = own if p == own_param else nested[p]
        try:
            kwargs[p] = model.model_validate(values)
        except ValidationError as e:
            err = e.errors()[0]
            path = tuple(err["loc"]) if p == own_param else (p, *err["loc"])
            raise SettingsError(f"{err['msg']} (got {err.get('input')!r})", path) from None
    return kwargs


def controller_problem(spec: str, base_dir: Path | None = None, settings: dict | None = None) -> SettingsError | None:
    """Why ``spec`` with ``settings`` names no usable controller (its ``path`` within the settings, () for the name),
    or None when it does."""
    if spec.startswith(POLICY_PREFIX) or spec == EXTERNAL:
        if settings:
            return SettingsError(f"{spec!r} takes no settings")
        if spec == EXTERNAL:
            return None
        path = policy_path(spec, base_dir)
        if not path.is_file():
            return SettingsError(f"policy checkpoint not found: {spec[len(POLICY_PREFIX) :]!r}")
        problem = _checkpoint_problem(path)
        return None if problem is None else SettingsError(f"{path} is not a marine-marl checkpoint: {problem}")
    if spec not in SCRIPTED:
        return SettingsError(f"unknown controller {spec!r}; known: {', '.join(CONTROLLER_NAMES)}, or policy:PATH")
    try:
        controller_kwargs(spec, settings or {})
    except SettingsError as e:
        return e
    return None


def _checkpoint_problem(path: Path) -> str | None:
    """Why ``path`` is no checkpoint, at a glance: it must be a zip archive as torch writes, whose pickle opens with
    the ``format`` key ``save_checkpoint`` writes first. Only the pickle's first opcodes are read (nothing is
    unpickled) and torch is not imported, seconds on every scenario check; ``load_checkpoint`` checks the rest (the
    format's version, the weights and their hash) when the policy is loaded."""
    if path.stat().st_size == 0:
        return "the file is empty"
    try:
        with zipfile.ZipFile(path) as archive:
            pickles = [n for n in archive.namelist() if n.count("/") == 1 and n.endswith("/data.pkl")]
            if len(pickles) != 1:
                return "a zip archive, but not one torch wrote"
            with archive.open(pickles[0]) as f:
                head = f.read(4096)  # the format key comes first
    except zipfile.BadZipFile:
        return "not a zip archive, as torch writes checkpoints"
    except (OSError, EOFError, RuntimeError, NotImplementedError, zlib.error) as e:
        return f"cannot read the archive ({e})"
    strings = []
    try:
        for op, arg, _ in pickletools.genops(io.BytesIO(head)):
            if "UNICODE" in op.name:
                strings.append(arg)
                if len(strings) == 2:
                    break
    except ValueError:  # not a pickle, or the 4 KB end mid-opcode
        pass
    return None if len(strings) == 2 and strings[0] == "format" else "its pickle does not start with a format key"


def make_controller(
    spec: str,
    vessels,
    layout_for: Callable | None = None,
    base_dir: Path | None = None,
    settings: dict | None = None,
) -> Controller:
    """The controller named ``spec`` for ships of the given vessel types, a (B, N) array of names, with the scripted
    one's ``settings``. A policy's checkpoint must fit ``layout_for(layout_name)``, the environment's layout of the
    kind the checkpoint names."""
    if spec.startswith(POLICY_PREFIX):
        from marine_marl.controllers.policy import PolicyController  # torch loads only when a policy drives

        return PolicyController(policy_path(spec, base_dir), layout_for)
    if spec not in SCRIPTED:
        raise ValueError(f"{spec!r} is not a scripted controller; scripted: {', '.join(SCRIPTED)}")
    return SCRIPTED[spec](vessels, **controller_kwargs(spec, settings or {}))


def make_controllers(
    ships: Sequence[Sequence], driven: np.ndarray, vessels, layout_for: Callable, base_dirs: Sequence[Path]
) -> list[tuple[Controller, np.ndarray]]:
    """One controller per name and settings among the ``driven`` (B, N) ships of ``ships`` (B rows of N scenario
    ships, ``controller_name`` and ``controller_settings`` each), with the (B, N) mask of the ships it drives; a
    policy's relative path is read from its environment's ``base_dirs[b]``."""
    keys = np.array([[_key(s) for s in row] for row in ships])
    built = []
    for key in np.unique(keys[driven]):
        mask = driven & (keys == key)
        b, i = np.argwhere(mask)[0]
        ship = ships[b][i]
        controller = make_controller(ship.controller_name, vessels, layout_for, base_dirs[b], ship.controller_settings)
        built.append((controller, mask))
    return built


def _key(ship) -> str:
    """Ships of one key share a controller: its name, and its settings when it has any."""
    settings = ship.controller_settings
    return ship.controller_name + (json.dumps(settings, sort_keys=True) if settings else "")
