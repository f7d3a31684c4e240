"""Load a scenario file: YAML -> validated Scenario, with every problem reported by file, key path and line.

Checks beyond the schema need the vessel types, the controllers and the chart: speed within the vessel's maximum,
known controller, map present and well-formed, starts and goals in water, ships not starting in collision.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml
from pydantic import ValidationError

from marine_marl.controllers import controller_problem
from marine_marl.errors import ChartError, InputError, ScenarioError, parse_yaml, read_text_file
from marine_marl.scenario.schema import Scenario
from marine_marl.vessel import load_vessel_type

_UNITS = {"_kn": "knots", "_nm": "nautical miles", "_deg": "degrees", "_ms": "m/s", "_m": "metres", "_s": "seconds"}


def _key_path(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _line_index(node, path=(), index=None, dups=None):
    """Map each key path in a composed YAML tree to its 1-based line; collect duplicate keys."""
    index = {} if index is None else index
    dups = [] if dups is None else dups
    index[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen = set()
        for k, v in node.value:
            key = k.value if isinstance(k, yaml.ScalarNode) else str(k.value)
            if key in seen:
                dups.append((path + (key,), k.start_mark.line + 1))
            seen.add(key)
            index[path + (key,)] = k.start_mark.line + 1
            _line_index(v, path + (key,), index, dups)
            index[path + (key,)] = k.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            _line_index(v, path + (i,), index, dups)
    return index, dups


def _line_of(index: dict, loc: tuple) -> int | None:
    for n in range(len(loc), -1, -1):
        if tuple(loc[:n]) in index:
            return index[tuple(loc[:n])]
    return None


def _describe(err: dict) -> str:
    """A pydantic error in the scenario author's words, with the unit when a number was given as text."""
    loc, kind, given = err["loc"], err["type"], err.get("input")
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "required key is missing"
    msg = err["msg"].removeprefix("Value error, ")
    last = next((p for p in reversed(loc) if isinstance(p, str)), "")
    unit = next((u for suffix, u in _UNITS.items() if last.endswith(suffix)), None)
    if kind.startswith(("float", "int")) and isinstance(given, str) and _is_number(given):
        # YAML 1.1 reads 1e3 as text: its floats need a dot and a signed exponent
        return f"{msg}: got {given!r}, which YAML reads as text; write it unquoted, any exponent as in 1.0e+3"
    if kind.startswith(("float", "int")) and isinstance(given, str) and unit:
        return f"{msg}: got {given!r}; give a plain number in {unit} (the unit is in the key's name)"
    return f"{msg} (got {given!r})" if kind not in ("model_type", "value_error") and given is not None else msg


def _is_number(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file; raise ScenarioError listing every problem found. The file is read within
    the bounds of ``read_text_file`` and ``parse_yaml`` (size, UTF-8, nesting, aliases)."""
    path = Path(path)
    try:
        text = read_text_file(path, "scenario file")
    except InputError as e:
        raise ScenarioError([e]) from None
    return load_scenario_text(text, file=str(path), base_dir=path.parent)


def load_scenario_text(text: str, file: str = "<string>", base_dir: Path | None = None) -> Scenario:
    try:
        node, data = parse_yaml(text, file)
    except InputError as e:
        raise ScenarioError([e]) from None
    if not isinstance(data, dict):
        raise ScenarioError(
            [InputError("a scenario file must be a mapping of keys (name, ships, ...)", file=file, line=1)]
        )
    index, dups = _line_index(node)
    errors = [InputError("duplicate key", file=file, key=_key_path(p), line=ln) for p, ln in dups]
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as e:
        errors += [
            InputError(_describe(err), file=file, key=_key_path(err["loc"]) or None, line=_line_of(index, err["loc"]))
            for err in e.errors()
        ]
        raise ScenarioError(errors) from None
    scenario.read_from(Path(base_dir) if base_dir is not None else Path.cwd())
    errors += _check_semantics(scenario, file, index)
    if errors:
        raise ScenarioError(errors)
    return scenario


def _check_semantics(sc: Scenario, file: str, index: dict) -> list[InputError]:
    errors: list[InputError] = []

    def err(problem, *loc):
        errors.append(InputError(problem, file=file, key=_key_path(loc), line=_line_of(index, loc)))

    for i, ship in enumerate(sc.ships):
        try:
            vt = load_vessel_type(ship.vessel)
        except InputError as e:
            err(e.problem, "ships", i, "vessel")
        else:
            if ship.speed_kn > vt.max_speed_kn:
                err(
                    f"{ship.speed_kn} kn is above the {vt.name} maximum of {vt.max_speed_kn} kn", "ships", i, "speed_kn"
                )
        problem = controller_problem(ship.controller_name, sc.base_dir, ship.controller_settings)
        if problem:
            err(problem.problem, "ships", i, "controller", *problem.path)

    try:
        chart = sc.chart()
    except ChartError as e:
        err(f"{e.problem} ({e.file}{': ' + e.key if e.key else ''})", "map")
        return errors

    d_col = sc.collision_distance_nm
    for i, ship in enumerate(sc.ships):
        points = [("start", None, ship.start)] + [("waypoints", j, p) for j, p in enumerate(ship.waypoints)]
        points.append(("goal", None, ship.goal))
        for key, j, p in points:
            loc = ("ships", i, key) if j is None else ("ships", i, key, j)
            x0, y0, x1, y1 = chart.bounds
            if not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
                err(f"{list(p)} nm is outside the chart ({x0:.2f}..{x1:.2f}, {y0:.2f}..{y1:.2f} nm)", *loc)
            elif not chart.is_water(*p):
                err(f"{list(p)} nm is on land", *loc)
            elif key == "start" and chart.distance_to_land(*p) <= d_col:
                err(
                    f"{list(p)} nm is within the collision distance ({d_col} nm) of land: the ship would start "
                    f"grounded",
                    *loc,
                )

    starts = np.array([s.start for s in sc.ships])
    gap = np.hypot(*(starts[:, None, :] - starts[None, :, :]).transpose(2, 0, 1))
    for i in range(len(sc.ships)):
        for j in range(i):
            if gap[i, j] <= d_col:
                err(
                    f"starts {gap[i, j]:.3f} nm from {sc.ships[j].id}, within the collision distance ({d_col} nm)",
                    "ships",
                    i,
                    "start",
                )
    return errors
