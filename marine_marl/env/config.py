"""Environment configuration: every number of sensing, rewards and the action rule, with the paper's defaults.

``marine_marl.parallel_env(scenario, **overrides)`` takes these fields as keyword overrides, e.g.
``radar={"range_nm": 3.0}`` or ``free_speed_kn=None``; the ``run``, ``evaluate``, ``benchmark`` and ``reproduce``
commands take them from a YAML file with ``--env FILE`` (``read_env_config``).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from marine_marl.env.course_authority import CourseAuthorityConfig
from marine_marl.errors import InputError, read_yaml_mapping
from marine_marl.rewards.terms import RewardConfig
from marine_marl.sensing.action_area import ActionAreaConfig
from marine_marl.sensing.encounter import EncounterConfig
from marine_marl.sensing.radar import RadarConfig
from marine_marl.sensing.ship_domain import DomainConfig
from marine_marl.vessel.dynamics import MAX_SUBSTEP_S


class EnvConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    radar: RadarConfig = Field(default_factory=RadarConfig, description="The radar lines (Eq. 15).")
    domain: DomainConfig = Field(default_factory=DomainConfig, description="The ship domain (Eq. 1).")
    action_area: ActionAreaConfig = Field(default_factory=ActionAreaConfig, description="The action area (Eq. 2).")
    encounter: EncounterConfig = Field(
        default_factory=EncounterConfig, description="Encounter types (Rules 13-17) and their COLREGs judgement."
    )
    rewards: RewardConfig = Field(
        default_factory=RewardConfig, description="Eq. 18-22 weights; d_collision and d_goal come from the scenario."
    )
    free_speed_kn: float | None = Field(
        14.0,
        ge=0.0,
        description="Commanded speed of a caller-driven ship while no "
        "TS is in its action area (§3.3.2); None: the "
        "action's speed always applies.",
    )
    speed_authority: Literal["duty", "action_area"] = Field(
        "duty",
        description="When the speed action of a "
        "caller-driven or learned ship applies: duty, while a "
        "TS in its action area sets it a duty to act (head-on, "
        "overtaking, giving way) or is in its domain, the "
        "speed held otherwise (Rule 17); action_area, while any "
        "TS is in its action area (§3.3.2 read alone).",
    )
    encounter_speed_max: Literal["vessel", "free"] = Field(
        "vessel",
        description="The most a speed action gets while a TS is in the action area: vessel, the vessel's maximum "
        "(§3.3.2 read alone); free, free_speed_kn, the vessel's maximum only while a TS is inside the ship's domain "
        "(immediate danger, Rules 2 and 8): the speed authority prevents collisions, it does not make up time.",
    )
    course_authority: CourseAuthorityConfig = Field(
        default_factory=CourseAuthorityConfig,
        description="How far the rudder action of a caller-driven or learned ship applies in an encounter, held as "
        'the COLREGs judge holds it (docs/model.md, "Steering in an encounter"); off by default.',
    )
    transit_autopilot: bool = Field(
        True,
        description="While no TS is in its action area and the track to the point "
        "it steers for keeps route_sight_clearance_nm from land, a ship driven by a "
        "trained policy (policy:PATH) is steered for that point by the autopilot: the "
        "action area times collision avoidance (§2.2). A caller-driven ship keeps "
        "its rudder unless transit_autopilot_learning is steer. Off: the policy's rudder always applies.",
    )
    transit_autopilot_learning: Literal["off", "steer", "teach"] = Field(
        "off",
        description="The transit autopilot and the ships the caller drives (a learner's), in transit: steer, it "
        "steers them as it steers a policy-driven ship, so that training sees the transits evaluation does; teach, "
        "they steer themselves and it only says what it would give (DAgger's expert). Either way the learner's "
        "view reports its rudder (``info['teacher']``; with steer also ``info['override']``), which PPO's "
        'imitation_coef teaches the policy to give itself (docs/model.md, "Learning the transit").',
    )
    contacts: bool = Field(
        False,
        description="Each radar line also reports the ship it sees, as ARPA tracking of a "
        "radar target would: a ship flag and the ship's velocity relative "
        "to the observer along and across the line (kn), after Eq. 16's "
        "numbers. Off: the paper's observation (Eq. 14-16).",
    )
    episode_end: Literal["all", "own"] = Field(
        "all",
        description="all: an environment's episode lasts until every "
        "ship has ended; own: it ends with its own ship "
        "(training, where the OS is the learner).",
    )
    goal_distance_cap_nm: float = Field(
        10.0,
        gt=0.0,
        description="The observed distance to the goal is capped "
        "here, so every chart has the same observation box "
        "and a policy moves between charts.",
    )
    waypoint_acceptance_nm: float = Field(0.2, gt=0.0, description="A route point within this is passed, nm.")
    route_sight_clearance_nm: float = Field(
        0.2,
        gt=0.0,
        description="A route point is in sight (a ship's "
        "waypoints_in_sight, the transit autopilot) when the straight track to "
        "it keeps more than this from land, nm.",
    )
    segment_cell_nm: float = Field(
        0.75,
        gt=0.0,
        description="Cell of the coastline segment grid, nm: speed alone, every reading is exact whatever the cell "
        '(docs/experiments.md, "Throughput of the env and of training").',
    )
    max_substep_s: float = Field(
        MAX_SUBSTEP_S, gt=0.0, le=0.5, description='Longest physics substep, s (docs/model.md, "Integration").'
    )
    threads_min_envs: int = Field(
        32,
        ge=1,
        description="Batches of at least this many environments spread physics, "
        "radar and encounters over numba's threads (same numbers either way).",
    )

    @model_validator(mode="after")
    def _a_ceiling_needs_a_free_speed(self):
        if self.encounter_speed_max == "free" and self.free_speed_kn is None:
            raise ValueError("encounter_speed_max 'free' caps the speed at free_speed_kn: give free_speed_kn")
        return self


def env_config(**overrides) -> EnvConfig:
    """EnvConfig with keyword overrides; a bad one is an InputError naming the key."""
    try:
        return EnvConfig.model_validate(overrides)
    except ValidationError as e:
        err = e.errors()[0]
        key = ".".join(str(p) for p in err["loc"])
        raise InputError(f"{err['msg']} (got {err.get('input')!r})", file="environment overrides", key=key) from None


def read_env_config(path) -> EnvConfig:
    """EnvConfig from a YAML file of its fields (e.g. ``speed_authority: action_area``); an InputError names the file
    and the key."""
    try:
        return env_config(**read_yaml_mapping(path, "environment config"))
    except InputError as e:
        raise InputError(e.problem, file=str(path), key=e.key, line=e.line) from None
