"""Vessel types as data: Table 1 particulars, the documented derivation of usv7m, located errors for bad files."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from marine_marl.errors import InputError
from marine_marl.vessel import load_vessel_file, load_vessel_type, vessel_type_names
from marine_marl.vessel.vessel_type import _TYPES

USV7M = Path(str(_TYPES / "usv7m.yaml"))

# Hoerner's 2D cross-flow drag coefficient against B/2T (Hoerner 1965, as digitised in Fossen's MSS), the rows
# around the usv7m section.
HOERNER = np.array([[2.31288, 0.630693], [2.59998, 0.596186], [3.00877, 0.586846]])


def test_usv7m_is_table_1():
    vt = load_vessel_type("usv7m")
    assert (vt.length_m, vt.beam_m, vt.draft_m) == (7.0, 3.66, 0.56)
    assert (vt.hull_mass_kg, vt.payload_kg, vt.mass_kg) == (544.0, 270.0, 814.0)
    assert (vt.max_speed_kn, vt.max_rudder_deg, vt.power_kw) == (20.0, 25.0, 29.828)


def test_every_packaged_type_loads():
    names = vessel_type_names()
    assert "usv7m" in names
    for name in names:
        assert load_vessel_type(name).name == name


def test_usv7m_coefficients_follow_the_documented_derivation():
    """docs/model.md, 'Parameters': each number in usv7m.yaml recomputed from Table 1 and the stated assumptions."""
    vt = load_vessel_type("usv7m")
    rho, L, T, m = 1025.0, 7.0, 0.56, 814.0
    u_max = 20 * 1852 / 3600
    nabla = m / rho
    d = math.sqrt(nabla * math.tan(math.radians(20.0)) / (0.75 * L))  # keel depth of a 20° deep V, C_P 0.75
    b = 2 * d / math.tan(math.radians(20.0))
    a = rho * math.pi * d**2 / 2
    c_d = float(np.interp(b / (2 * d), HOERNER[:, 0], HOERNER[:, 1]))
    m22, m33 = m + a * L, m * (0.25 * L) ** 2 + a * L**3 / 12
    resistance = 0.5 * 29828.0 / u_max
    span = T - d
    aspect = span / 0.25
    expected = {
        ("yaw_gyration_radius_m",): 0.25 * L,
        ("added_mass", "X_udot"): -2.7 * rho * nabla ** (5 / 3) / L**2,
        ("added_mass", "Y_vdot"): -a * L,
        ("added_mass", "N_rdot"): -a * L**3 / 12,
        ("damping", "X_u"): -0.1 * resistance / u_max,
        ("damping", "X_uu"): -0.9 * resistance / u_max**2,
        ("damping", "Y_v"): -m22 / 10,
        ("damping", "Y_uv"): -a,
        ("damping", "Y_ur"): a * L / 2,
        ("damping", "Y_vv"): -rho * d * L * c_d / 2,
        ("damping", "N_r"): -m33 / 10,
        ("damping", "N_uv"): a * L / 2,
        ("damping", "N_ur"): -a * L**2 / 4,
        ("damping", "N_rr"): -rho * d * c_d * L**4 / 64,
        ("rudder", "area_m2"): span * 0.25,
        ("rudder", "normal_force_slope"): 6.13 * aspect / (aspect + 2.25),
        ("rudder", "x_m"): -L / 2,
        ("propulsion", "bollard_thrust_n"): 8 * 9.80665 * 29.828,
    }
    for path, value in expected.items():
        got = vt
        for key in path:
            got = getattr(got, key)
        assert got == pytest.approx(value, rel=2e-3), path


def bad_file(tmp_path, **changes):
    raw = yaml.safe_load(USV7M.read_text())
    for dotted, value in changes.items():
        node = raw
        *parents, last = dotted.split("__")
        for p in parents:
            node = node[p]
        if value is None:
            del node[last]
        else:
            node[last] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(InputError) as e:
        load_vessel_file(path)
    assert e.value.file == str(path)
    return e.value


@pytest.mark.parametrize(
    ("changes", "key"),
    [
        ({"damping__X_uu": "lots"}, "damping.X_uu"),
        ({"added_mass__Y_vdot": 100.0}, "added_mass.Y_vdot"),  # negative added mass: the Clarke pitfall
        ({"rudder__colour": "red"}, "rudder.colour"),
        ({"length_m": None}, "length_m"),
        ({"damping__X_uu": -20.0}, "damping.X_uu"),  # full power no longer balances the resistance at 20 kn
    ],
)
def test_bad_vessel_file_names_file_and_key(tmp_path, changes, key):
    assert bad_file(tmp_path, **changes).key == key


def test_yaml_syntax_error_gives_the_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nlength_m: [7.0\nbeam_m: 3\n")
    with pytest.raises(InputError) as e:
        load_vessel_file(path)
    assert e.value.file == str(path)
    assert e.value.line is not None


def test_unknown_type_lists_the_known_ones():
    with pytest.raises(InputError) as e:
        load_vessel_type("supertanker")
    assert "supertanker" in e.value.problem
    assert "usv7m" in e.value.problem
