"""The scenario file's schema. Keys carry their unit in their name (``speed_kn``, ``dt_s``, ``start`` in nm).

Defaults are the paper's: a 5 s decision step and a 1000-step cap (docs/model.md, "Frames, units and time"), the
collision and goal distances of Table 2, still water (§4.1)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    StrictBool,
    StrictFloat,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from marine_marl.controllers import CONTROLLER_NAMES, POLICY_PREFIX, SCRIPTED, controller_problem
from marine_marl.errors import InputError
from marine_marl.geo.chart import Chart
from marine_marl.vessel import vessel_type_names
from marine_marl.vessel.disturbances import Disturbances

# The roles a controller may be given for a whole set of scenarios, whatever its ships are called (``with_roles``)
ROLES = {"all": "every ship", "os": "the own ship", "ts": "every TS"}

# Numbers are strict: pydantic would read a YAML true as 1 and a quoted '7' as 7. StrictFloat still takes an int.
Point = tuple[StrictFloat, StrictFloat]


def _integer_not_bool_or_text(v):
    if isinstance(v, bool | str):
        raise PydanticCustomError("int_type", "Input should be a valid integer")
    return v


Count = Annotated[int, BeforeValidator(_integer_not_bool_or_text)]  # unlike StrictInt, still takes 1000.0

MAX_SHIPS = 100
# Ship pairs times steps: what an episode's records (ranges, encounters per pair per step) and its work grow with.
MAX_PAIR_STEPS = 25_000_000


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class Origin(_Strict):
    lat: StrictFloat = Field(ge=-90.0, le=90.0, description="Latitude of the local plane's origin, deg north.")
    lon: StrictFloat = Field(ge=-180.0, le=180.0, description="Longitude of the local plane's origin, deg east.")


class Ship(_Strict):
    id: str = Field(
        pattern=r"^[A-Za-z][A-Za-z0-9_]*$", max_length=32, description="Agent name in the environment, e.g. os, ts1."
    )
    role: Literal["own", "target"] = Field(description="own: the ship under test (OS); target: a TS.")
    vessel: str = Field("usv7m", description="Vessel type (marine_marl/vessel/types/NAME.yaml).")
    start: Point = Field(description="Start position [x, y], nm (x east, y north).")
    goal: Point | None = Field(None, description="Goal [x, y], nm. Default: the last waypoint.")
    waypoints: list[Point] = Field(
        default_factory=list, description="Points to pass before the goal, nm; the route is waypoints then goal."
    )
    waypoints_in_sight: bool = Field(
        False,
        description="Steer for the farthest route point in sight (the env's "
        "route_sight_clearance_nm) instead of each in turn: a voyage plan's turning "
        "points, which a ship pushed off its route need not go back to.",
    )
    heading_deg: StrictFloat | None = Field(
        None, description="Initial heading, compass deg. Default: toward the route's first point."
    )
    speed_kn: StrictFloat = Field(ge=0.0, description="Initial and commanded speed, kn.")
    controller: str | dict[str, Any] = Field(
        "constant",
        description="constant, waypoints, colregs, dwa, apf, vo, external, or policy:PATH; a scripted one with "
        "settings as a mapping, e.g. {name: dwa, horizon_s: 90, autopilot: {lambda_: 0.4}} (marine-marl config "
        "show --controller NAME lists them).",
    )

    @property
    def controller_name(self) -> str:
        return self.controller if isinstance(self.controller, str) else self.controller["name"]

    @property
    def controller_settings(self) -> dict[str, Any]:
        """The scripted controller's settings (``controller: {name: ..., ...}``), {} when named alone."""
        return {} if isinstance(self.controller, str) else {k: v for k, v in self.controller.items() if k != "name"}

    @field_validator("controller")
    @classmethod
    def _controller_has_a_name(cls, v):
        if isinstance(v, dict) and not isinstance(v.get("name"), str):
            raise ValueError("a controller with settings is a mapping with a name, e.g. {name: dwa, horizon_s: 90}")
        return v

    @model_validator(mode="after")
    def _normalise_route(self):
        if self.goal is None:
            if not self.waypoints:
                raise ValueError("give a goal or at least one waypoint")
            self.goal = self.waypoints[-1]
            self.waypoints = self.waypoints[:-1]
        if self.heading_deg is None:
            tx, ty = (self.waypoints or [self.goal])[0]
            dx, dy = tx - self.start[0], ty - self.start[1]
            if dx == 0.0 and dy == 0.0:
                raise ValueError("start equals the first route point: give heading_deg")
            self.heading_deg = math.degrees(math.atan2(dx, dy)) % 360.0  # compass: clockwise from north
        else:
            self.heading_deg %= 360.0
        return self

    @property
    def route(self) -> list[Point]:
        return [*self.waypoints, self.goal]


class Scenario(_Strict):
    name: str = Field(min_length=1, max_length=200, description="Short name, used in output files.")
    description: str = Field("", description="What the scenario tests.")
    map: str | None = Field(None, description="GeoJSON chart, relative to this file; omit for open water.")
    origin: Origin | None = Field(
        None, description="Local plane origin (lat, lon). Required with a map; default (0, 0) in open water."
    )
    open_water_half_width_nm: StrictFloat = Field(
        10.0, gt=0.0, le=200.0, description="Open water only: half width of the square world, nm."
    )
    # dt_s from 0.1 s: buffers that span a time window hold window / dt_s steps (1e-7 s asked for gigabytes)
    dt_s: StrictFloat = Field(5.0, ge=0.1, le=60.0, description="Decision interval, s (the paper's 5 s).")
    max_steps: Count = Field(1000, ge=1, le=100_000, description="Step cap (Table 2 m_max).")
    collision_distance_nm: StrictFloat = Field(0.136, gt=0.0, le=2.0, description="d_collision (Table 2), nm.")
    goal_distance_nm: StrictFloat = Field(0.12, gt=0.0, le=10.0, description="d_goal (Table 2), nm.")
    disturbances: Disturbances = Field(default_factory=Disturbances, description="Wind, waves, current (tau_w).")
    ts_pass_through: StrictBool = Field(
        False,
        description="Scripted TSs pass through each other: two TSs that both run a scripted controller never collide "
        "(fixed tracks, as the paper's TSs and standard encounter sets hold their courses). A collision with the own "
        "ship, or with a learned or caller-driven ship, always counts.",
    )
    ships: list[Ship] = Field(
        min_length=1, max_length=MAX_SHIPS, description="Every ship is an agent; exactly one has role own."
    )

    _base_dir: Path = PrivateAttr(default_factory=Path.cwd)
    _chart: Chart | None = PrivateAttr(default=None)

    @model_validator(mode="after")
    def _check_ships(self):
        if self.origin is None:
            if self.map is not None:
                raise ValueError("a scenario with a map needs an origin {lat, lon}")
            self.origin = Origin(lat=0.0, lon=0.0)
        ids = [s.id for s in self.ships]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise ValueError(f"ship ids must be unique; repeated: {', '.join(dup)}")
        n_own = sum(s.role == "own" for s in self.ships)
        if n_own != 1:
            raise ValueError(f"exactly one ship must have role 'own' (found {n_own})")
        if self.max_steps * len(self.ships) ** 2 > MAX_PAIR_STEPS:
            raise ValueError(
                f"{len(self.ships)} ships for {self.max_steps:,} steps is too much to simulate and record: keep "
                f"max_steps x ships² within {MAX_PAIR_STEPS:,} (e.g. {MAX_PAIR_STEPS // len(self.ships) ** 2:,} steps)"
            )
        return self

    @property
    def own_ship(self) -> Ship:
        return next(s for s in self.ships if s.role == "own")

    @property
    def base_dir(self) -> Path:
        """The folder relative paths in the scenario (map, ``policy:PATH``) are read from: the file's own."""
        return self._base_dir

    @property
    def map_path(self) -> Path | None:
        return None if self.map is None else self._base_dir / self.map

    def chart(self) -> Chart:
        """The scenario's chart in its local plane (loaded once)."""
        if self._chart is None:
            if self.map is None:
                self._chart = Chart.open_water(self.open_water_half_width_nm, (self.origin.lat, self.origin.lon))
            else:
                self._chart = Chart.from_geojson(self.map_path, (self.origin.lat, self.origin.lon))
        return self._chart

    def read_from(self, base_dir: Path) -> Scenario:
        """This scenario, its relative paths (map, ``policy:PATH``) read from ``base_dir``: its file's folder."""
        self._base_dir = Path(base_dir)
        return self

    def with_controllers(self, controllers: dict[str, str], key: str = "controllers") -> Scenario:
        """A copy whose ships named in ``controllers`` (ship id -> controller name, ``policy:PATH`` or ``external``)
        run those; an InputError at ``key`` for an unknown ship or controller."""
        ids = [s.id for s in self.ships]
        unknown = sorted(set(controllers) - set(ids))
        if unknown:
            raise InputError(f"no ship {unknown} in {self.name}; ships are {ids}", key=key)
        ships = []
        for ship in self.ships:
            spec = controllers.get(ship.id)
            if spec is not None:
                problem = controller_problem(spec, self.base_dir)
                if problem:
                    raise InputError(problem.problem, key=f"{key} {ship.id}")
                ship = ship.model_copy(update={"controller": spec})
            ships.append(ship)
        return self.model_copy(update={"ships": ships})  # keeps the file's folder and the loaded chart

    def with_roles(self, agents: dict[str, str], key: str = "--agents") -> Scenario:
        """A copy whose ships run the controllers ``agents`` gives their role (``ROLES``): ``all`` every ship, ``os``
        the own ship, ``ts`` every TS; ``os`` and ``ts`` stand over ``all``. An InputError at ``key`` for another
        role or a bad controller."""
        unknown = sorted(set(agents) - set(ROLES))
        if unknown:
            raise InputError(f"unknown role(s) {unknown}; roles are {', '.join(ROLES)}", key=key)
        by_id = {}
        for ship in self.ships:
            spec = agents.get("os" if ship.role == "own" else "ts", agents.get("all"))
            if spec is not None:
                by_id[ship.id] = spec
        return self.with_controllers(by_id, key=key)

    def with_chart(self, chart: Chart) -> Scenario:
        """A copy of the scenario whose ``chart()`` is ``chart`` instead of what ``map`` names: generated waters, or
        a chart built in code, which have no file."""
        scenario = self.model_copy()
        scenario._chart = chart
        return scenario


def json_schema() -> dict:
    """The JSON Schema (draft 2020-12) of scenario files, for editors: the pydantic schema with the controller and
    vessel names spelled out, so that a misspelt ``controller: colreg`` is caught while typing."""
    doc = {"$schema": "https://json-schema.org/draft/2020-12/schema", **Scenario.model_json_schema()}
    ship = doc["$defs"]["Ship"]["properties"]
    scripted = {"enum": list(SCRIPTED)}
    ship["controller"]["anyOf"] = [
        {"enum": list(CONTROLLER_NAMES)},
        {"type": "string", "pattern": f"^{POLICY_PREFIX}.+"},
        {"type": "object", "required": ["name"], "properties": {"name": scripted}},
    ]
    ship["vessel"]["enum"] = vessel_type_names()
    return doc
