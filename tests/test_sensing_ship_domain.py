"""The ship domain (Eq. 1): Wang's quaternion shape, its order, and d_collision < r_domain < r_a at 0-20 kn."""

import numpy as np
import pytest

from marine_marl.sensing.action_area import ActionAreaConfig
from marine_marl.sensing.radar import RadarConfig
from marine_marl.sensing.ship_domain import (
    DomainConfig,
    domain_extent,
    domain_radii,
    domain_violation,
    quadrant_radii,
)
from marine_marl.units import NM

CFG = DomainConfig()
L = 7.0
D_COLLISION = 0.136
SPEEDS = np.linspace(0.0, 20.0, 401)


def test_radii_follow_eq1_at_rest_and_at_the_reference_speed():
    at_rest = quadrant_radii(0.0, L, CFG)
    alphas = [CFG.alpha_fore, CFG.alpha_starboard, CFG.alpha_port, CFG.alpha_aft]
    np.testing.assert_allclose(at_rest, np.array(alphas) * L / NM)
    fore, _, port, _ = quadrant_radii(CFG.v_ref_kn, L, CFG)
    assert fore == pytest.approx(CFG.alpha_fore * (1 + CFG.kappa_fore) * L / NM)
    assert port == pytest.approx(CFG.alpha_port * (1 + CFG.kappa_port) * L / NM)
    assert quadrant_radii(-8.0, L, CFG) == pytest.approx(quadrant_radii(8.0, L, CFG))


def test_shape_is_fore_starboard_port_aft_at_every_speed():
    r = quadrant_radii(SPEEDS, L, CFG)
    assert (r[:, 0] > r[:, 1]).all()
    assert (r[:, 1] > r[:, 2]).all()
    assert (r[:, 2] > r[:, 3]).all()
    # Along the bow, starboard beam, port beam and stern the domain reaches the quadrant radii.
    axes = domain_radii(SPEEDS, L, np.deg2rad([0.0, 90.0, 270.0, 180.0]), CFG)
    np.testing.assert_allclose(axes, r, rtol=1e-12)


def test_vertices_lie_on_the_quarter_ellipses():
    theta = RadarConfig().bearings()
    r = domain_radii(14.0, L, theta, CFG)
    fore, stbd, port, aft = quadrant_radii(14.0, L, CFG)
    x, y = r * np.cos(theta), r * np.sin(theta)  # forward, starboard
    rx, ry = np.where(x >= 0, fore, aft), np.where(y >= 0, stbd, port)
    np.testing.assert_allclose((x / rx) ** 2 + (y / ry) ** 2, 1.0, rtol=1e-12)


def test_domain_sits_between_collision_distance_and_action_area():
    # Every direction, 0-20 kn: d_collision < r_domain < D_f <= r_a, also along the polygon's edges.
    theta = RadarConfig().bearings()
    r = domain_radii(SPEEDS, L, theta, CFG)
    inner = np.minimum(r, np.roll(r, -1, axis=-1)) * np.cos(np.pi / len(theta))  # lowest point of each edge
    assert inner.min() > D_COLLISION
    assert r.max() < ActionAreaConfig().d_f_nm
    lo, hi = domain_extent(L, 20.0, theta, CFG)
    assert lo == pytest.approx(r.min())
    assert hi == pytest.approx(r.max())
    assert (lo, hi) == pytest.approx((0.151, 0.476), abs=1e-3)


def test_batched_shape_and_violation_depth():
    theta = RadarConfig().bearings()
    r = domain_radii(np.array([[0.0, 14.0], [20.0, 5.0]]), L, theta, CFG)
    assert r.shape == (2, 2, len(theta))
    np.testing.assert_allclose(r[1, 0], domain_radii(20.0, L, theta, CFG))
    lengths = np.full_like(r, 5.0)
    lengths[0, 1, 0] = 0.3
    depth = domain_violation(lengths, r)
    assert depth[0, 1, 0] == pytest.approx(r[0, 1, 0] - 0.3)
    assert np.count_nonzero(depth) == 1


def test_rhombus_shape_index():
    rhombus = DomainConfig(shape_k=2.0)
    fore, stbd, _, _ = quadrant_radii(10.0, L, rhombus)
    r = domain_radii(10.0, L, np.array([np.pi / 4]), rhombus)[0]
    x = y = r / np.sqrt(2)
    assert x / fore + y / stbd == pytest.approx(1.0)
