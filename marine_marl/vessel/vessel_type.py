"""Vessel types as data: one YAML file per type in ``marine_marl/vessel/types/``.

A file holds the principal particulars (Table 1 for ``usv7m``) and the Fossen 3DOF coefficients derived from them, in SI
units and Fossen's sign convention (added masses and diagonal damping negative). docs/model.md derives every number of
``usv7m``; adding a vessel type is adding a file.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from marine_marl.errors import InputError, parse_yaml, read_text_file
from marine_marl.units import kn_to_ms

_TYPES = resources.files("marine_marl.vessel") / "types"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class AddedMass(_Strict):
    X_udot: float = Field(le=0.0, description="Surge added mass X_u̇, kg.")
    Y_vdot: float = Field(le=0.0, description="Sway added mass Y_v̇, kg.")
    N_rdot: float = Field(le=0.0, description="Yaw added inertia N_ṙ, kg m².")


class Damping(_Strict):
    """Hydrodynamic forces on the hull, Fossen's notation: X = X_u u + X_|u|u |u| u, and so on."""

    X_u: float = Field(le=0.0, description="Linear surge damping X_u, N s/m.")
    X_uu: float = Field(le=0.0, description="Quadratic surge damping X_|u|u, N s²/m².")
    Y_v: float = Field(le=0.0, description="Zero-speed linear sway damping Y_v, N s/m.")
    Y_uv: float = Field(le=0.0, description="Hull lift in sway Y_|u|v, kg/m.")
    Y_ur: float = Field(description="Sway force from yaw Y_|u|r, kg.")
    Y_vv: float = Field(le=0.0, description="Sway cross-flow drag Y_|v|v, kg/m.")
    N_r: float = Field(le=0.0, description="Zero-speed linear yaw damping N_r, N m s.")
    N_uv: float = Field(description="Yaw moment from sway N_|u|v (hull lift part; Munk moment is in C(ν)), kg.")
    N_ur: float = Field(le=0.0, description="Yaw damping N_|u|r, kg m.")
    N_rr: float = Field(le=0.0, description="Yaw cross-flow drag N_|r|r, kg m².")


class Rudder(_Strict):
    area_m2: float = Field(gt=0.0, description="Rudder area A_R, m².")
    normal_force_slope: float = Field(gt=0.0, description="Normal-force slope f_α, per rad.")
    x_m: float = Field(lt=0.0, description="Longitudinal position of the rudder stock from the CG, m (aft negative).")
    rate_deg_s: float = Field(gt=0.0, description="Steering-gear rate limit, deg/s.")


class Propulsion(_Strict):
    efficiency: float = Field(gt=0.0, le=1.0, description="Propulsive efficiency η_D: thrust power / shaft power.")
    bollard_thrust_n: float = Field(gt=0.0, description="Static (bollard) thrust, N.")
    astern_fraction: float = Field(ge=0.0, le=1.0, description="Astern thrust limit as a fraction of bollard thrust.")
    propeller_diameter_m: float = Field(gt=0.0, description="Propeller diameter; sets the slipstream on the rudder, m.")


class SpeedLoop(_Strict):
    kp_per_s: float = Field(gt=0.0, description="Proportional gain on the speed error, 1/s (thrust per m11).")
    ki_per_s2: float = Field(ge=0.0, description="Integral gain, 1/s² (thrust per m11).")


class Windage(_Strict):
    air_density_kg_m3: float = Field(1.225, gt=0.0)
    frontal_area_m2: float = Field(gt=0.0, description="Projected frontal area above water A_F, m².")
    lateral_area_m2: float = Field(gt=0.0, description="Projected lateral area above water A_L, m².")
    cx: float = Field(ge=0.0, description="Surge wind coefficient c_x (Fossen 2021, eq. 10.19).")
    cy: float = Field(ge=0.0, description="Sway wind coefficient c_y.")
    cn: float = Field(ge=0.0, description="Yaw wind coefficient c_n.")


class VesselType(_Strict):
    name: str
    description: str = ""
    length_m: float = Field(gt=0.0)
    beam_m: float = Field(gt=0.0)
    draft_m: float = Field(gt=0.0)
    hull_mass_kg: float = Field(gt=0.0)
    payload_kg: float = Field(ge=0.0)
    max_speed_kn: float = Field(gt=0.0)
    max_rudder_deg: float = Field(gt=0.0, lt=90.0)
    power_kw: float = Field(gt=0.0)
    water_density_kg_m3: float = Field(1025.0, gt=0.0, description="Density the coefficients were derived for.")
    yaw_gyration_radius_m: float = Field(gt=0.0, description="Radius of gyration in yaw about the CG, m.")
    added_mass: AddedMass
    damping: Damping
    rudder: Rudder
    propulsion: Propulsion
    speed_loop: SpeedLoop
    windage: Windage

    @property
    def mass_kg(self) -> float:
        return self.hull_mass_kg + self.payload_kg

    @property
    def yaw_inertia_kg_m2(self) -> float:
        return self.mass_kg * self.yaw_gyration_radius_m**2

    @property
    def max_speed_ms(self) -> float:
        return kn_to_ms(self.max_speed_kn)

    def resistance_n(self, u: float) -> float:
        """Calm-water resistance at surge speed u (m/s) from the surge damping law."""
        return -(self.damping.X_u * u + self.damping.X_uu * abs(u) * u)


# Full power must balance the resistance at max speed to this relative tolerance, or the speed range is a fiction.
_SPEED_FIT_TOL = 0.01


def _check_consistent(vt: VesselType, file: str) -> None:
    u = vt.max_speed_ms
    thrust = vt.propulsion.efficiency * vt.power_kw * 1e3 / u
    if abs(vt.resistance_n(u) - thrust) > _SPEED_FIT_TOL * thrust:
        raise InputError(
            f"full power gives {thrust:.1f} N of thrust at max_speed_kn but the surge damping gives "
            f"{vt.resistance_n(u):.1f} N of resistance: refit X_u/X_uu so that they balance",
            file=file,
            key="damping.X_uu",
        )


def load_vessel_file(path: str | Path) -> VesselType:
    """Load and check one vessel data file; every problem is an InputError naming the file and the key."""
    file = str(path)
    raw = parse_yaml(read_text_file(path, "vessel file"), file)[1]
    if not isinstance(raw, dict):
        raise InputError("a vessel file must be a mapping of keys to values", file=file)
    try:
        vt = VesselType.model_validate(raw)
    except ValidationError as exc:
        err = exc.errors()[0]
        key = ".".join(str(p) for p in err["loc"]) or None
        raise InputError(err["msg"], file=file, key=key) from None
    _check_consistent(vt, file)
    return vt


def vessel_type_names() -> list[str]:
    """Names of the packaged vessel types, sorted."""
    return sorted(p.name[: -len(".yaml")] for p in _TYPES.iterdir() if p.name.endswith(".yaml"))


def load_vessel_type(name: str) -> VesselType:
    """The packaged vessel type ``name`` (e.g. ``usv7m``, the paper's Table 1 USV)."""
    names = vessel_type_names()
    if name not in names:
        raise InputError(f"unknown vessel type {name!r}; known types: {', '.join(names)}")
    file = _TYPES / f"{name}.yaml"
    with resources.as_file(file) as path:
        vt = load_vessel_file(path)
    if vt.name != name:
        raise InputError(f"the file defines {vt.name!r}, not {name!r}", file=str(file), key="name")
    return vt
