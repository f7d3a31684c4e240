"""Radar lines against hand-computed geometry: shores, the chart edge, ships at known range and bearing."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from synthetic import synthetic_channel

from marine_marl.geo.segment_index import SegmentGrid
from marine_marl.sensing.action_area import ActionAreaConfig, action_area_radius
from marine_marl.sensing.radar import RadarConfig, RadarHit, cast_radar, cast_ray

CFG = RadarConfig()
SPACING = 2 * np.pi / CFG.n_lines
FAR_BOX = np.array(
    [[-50.0, -50.0, 50.0, -50.0], [50.0, -50.0, 50.0, 50.0], [50.0, 50.0, -50.0, 50.0], [-50.0, 50.0, -50.0, -50.0]]
)  # a chart edge out of radar range


def _brute_ray(seg, o, d, t_max):
    """Nearest t >= 0 where o + t d meets a segment, by solving every segment in numpy."""
    a, e = seg[:, :2], seg[:, 2:] - seg[:, :2]
    w = a - o
    denom = d[0] * e[:, 1] - d[1] * e[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / denom
        s = (w[:, 0] * d[1] - w[:, 1] * d[0]) / denom
    ok = (denom != 0) & (t >= 0) & (s >= 0) & (s <= 1)
    return min(t_max, t[ok].min()) if ok.any() else t_max


@pytest.mark.parametrize("cell_nm", [0.05, 0.3, 2.0])
def test_rays_equal_brute_force(cell_nm):
    seg, _ = synthetic_channel(600, length_nm=6.0, seed=3)
    g = SegmentGrid.build(seg, cell_nm)
    rng = np.random.default_rng(4)
    for _ in range(400):
        o = rng.uniform([-1.0, -3.0], [7.0, 3.0])  # some origins lie off the grid
        a = rng.uniform(0, 2 * np.pi)
        d = np.array([np.sin(a), np.cos(a)])
        got = cast_ray(g.kernel_args(), 0, o[0], o[1], d[0], d[1], 5.0)
        assert got == pytest.approx(_brute_ray(seg, o, d, 5.0), abs=1e-12)


def test_rays_across_open_water_equal_brute_force():
    # Few short segments in a wide box: rays jump across empty blocks of fine cells.
    rng = np.random.default_rng(9)
    a = rng.uniform(-9, 9, (30, 2))
    seg = np.vstack([np.hstack([a, a + rng.uniform(-0.3, 0.3, (30, 2))]), 2 * FAR_BOX / 10])
    g = SegmentGrid.build(seg, 0.05)
    assert g.cell_clearance.max() > 20
    for _ in range(2000):
        o = rng.uniform(-10, 10, 2)
        b = rng.uniform(0, 2 * np.pi)
        d = np.array([np.sin(b), np.cos(b)])
        assert cast_ray(g.kernel_args(), 0, *o, *d, 8.0) == pytest.approx(_brute_ray(seg, o, d, 8.0), abs=1e-12)


def test_axis_aligned_rays_and_grid_edges():
    box = np.array([[-2.0, -2.0, 2.0, -2.0], [2.0, -2.0, 2.0, 2.0], [2.0, 2.0, -2.0, 2.0], [-2.0, 2.0, -2.0, -2.0]])
    g = SegmentGrid.build(box, 0.5)
    for d, want in (((0.0, 1.0), 2.0), ((1.0, 0.0), 2.0), ((0.0, -1.0), 2.0), ((-1.0, 0.0), 2.0)):
        assert cast_ray(g.kernel_args(), 0, 0.0, 0.0, *d, 5.0) == pytest.approx(want)
    # From outside the grid, looking in: the near edge.
    assert cast_ray(g.kernel_args(), 0, -4.0, 0.5, 1.0, 0.0, 5.0) == pytest.approx(2.0)
    assert cast_ray(g.kernel_args(), 0, -4.0, 0.5, -1.0, 0.0, 5.0) == 5.0


def test_concatenated_charts_keep_their_own_segments():
    a = SegmentGrid.build(np.array([[-1.0, 1.0, 1.0, 1.0]]), 0.25)  # a shore 1 nm north
    b = SegmentGrid.build(np.array([[-1.0, 3.0, 1.0, 3.0], [-1.0, 0.5, -0.5, 0.5]]), 0.4)
    g = SegmentGrid.concat([a, b])
    assert g.n_charts == 2
    assert cast_ray(g.kernel_args(), 0, 0.0, 0.0, 0.0, 1.0, 5.0) == pytest.approx(1.0)
    assert cast_ray(g.kernel_args(), 1, 0.0, 0.0, 0.0, 1.0, 5.0) == pytest.approx(3.0)
    assert cast_ray(g.kernel_args(), 1, -0.7, 0.0, 0.0, 1.0, 5.0) == pytest.approx(0.5)


def test_an_empty_chart_sees_nothing():
    g = SegmentGrid.build(np.zeros((0, 4)), 0.5)
    assert cast_ray(g.kernel_args(), 0, 0.3, 0.3, 0.0, 1.0, 5.0) == 5.0


def one_ship(grid, pos, heading_deg, others=(), active=None):
    """Radar of ship 0 at ``pos`` (nm) heading ``heading_deg``, with other ships at ``others`` [(x, y), ...]."""
    p = np.array([[pos, *others]], dtype=float)
    h = np.zeros(p.shape[:2])
    h[0, 0] = np.deg2rad(heading_deg)
    act = np.ones(p.shape[:2], bool) if active is None else np.array([active])
    lengths, hit, _ = cast_radar(grid, 0, p, h, act, CFG)
    return lengths[0, 0], hit[0, 0]


@pytest.mark.parametrize("heading_deg", [0.0, 90.0, 217.0])
def test_straight_shore_reads_d_over_cos(heading_deg):
    # A straight shore 1.3 nm ahead of the bow, whatever the heading.
    d, psi = 1.3, np.deg2rad(heading_deg)
    ahead, across = np.array([np.sin(psi), np.cos(psi)]), np.array([np.cos(psi), -np.sin(psi)])
    shore = np.hstack([d * ahead - 40 * across, d * ahead + 40 * across])[None]
    grid = SegmentGrid.build(np.vstack([shore, FAR_BOX]), 0.25)
    lengths, hit = one_ship(grid, (0.0, 0.0), heading_deg)
    theta = CFG.bearings()
    cos = np.cos(theta)
    sees = (cos > 0) & (d / np.where(cos > 0, cos, 1) < CFG.range_nm)
    assert lengths[0] == pytest.approx(d)
    np.testing.assert_allclose(lengths[sees], d / cos[sees], rtol=1e-12)
    np.testing.assert_array_equal(lengths[~sees], CFG.range_nm)
    np.testing.assert_array_equal(hit, np.where(sees, RadarHit.LAND, RadarHit.NONE))


def test_chart_edge_is_an_obstacle():
    box = np.array([[-2.0, -2.0, 2.0, -2.0], [2.0, -2.0, 2.0, 2.0], [2.0, 2.0, -2.0, 2.0], [-2.0, 2.0, -2.0, -2.0]])
    lengths, hit = one_ship(SegmentGrid.build(box, 0.5), (0.0, 0.0), 0.0)
    theta = CFG.bearings()
    want = 2.0 / np.maximum(np.abs(np.cos(theta)), np.abs(np.sin(theta)))  # distance to the square's edge
    np.testing.assert_allclose(lengths, want, rtol=1e-12)
    assert (hit == RadarHit.LAND).all()


def test_ship_on_a_line_reads_its_near_edge():
    grid = SegmentGrid.build(FAR_BOX, 1.0)
    rng_nm, line = 2.0, 3
    bearing = line * SPACING + np.deg2rad(20.0)  # line 3's compass bearing with the OS heading 20°
    ts = (rng_nm * np.sin(bearing), rng_nm * np.cos(bearing))
    lengths, hit = one_ship(grid, (0.0, 0.0), 20.0, others=[ts])
    radius = max(CFG.ship_radius_nm, rng_nm * np.sin(CFG.min_half_angle * SPACING))
    assert lengths[line] == pytest.approx(rng_nm - radius)
    assert hit[line] == RadarHit.SHIP
    others = np.arange(CFG.n_lines) != line
    assert (hit[others] == RadarHit.NONE).all()
    assert (lengths[others] == CFG.range_nm).all()


def test_ship_up_close_reads_its_hull_on_several_lines():
    grid = SegmentGrid.build(FAR_BOX, 1.0)
    lengths, hit = one_ship(grid, (0.0, 0.0), 0.0, others=[(0.0, 0.004)])  # 7.4 m ahead: within 4 hull lengths
    r = CFG.ship_radius_nm
    assert lengths[0] == pytest.approx(0.004 - r)
    # Line 1 at 9.73°: the chord through a disc of radius r centred 0.004 nm ahead.
    phi = SPACING
    assert lengths[1] == pytest.approx(0.004 * np.cos(phi) - np.sqrt(r**2 - (0.004 * np.sin(phi)) ** 2))
    assert (hit == RadarHit.SHIP).sum() == 5  # lines 35, 36, 0, 1, 2: the hull subtends ±28°


@settings(max_examples=300, deadline=None)
@given(
    v_rel=st.floats(0.0, 40.0),
    frac=st.floats(0.01, 0.999),
    bearing=st.floats(0.0, 360.0),
    heading=st.floats(0.0, 360.0),
)
def test_every_ts_inside_the_action_area_is_on_some_line(v_rel, frac, bearing, heading):
    r_a = float(action_area_radius(v_rel, ActionAreaConfig()))
    assert r_a <= CFG.range_nm
    d, b = frac * r_a, np.deg2rad(bearing)
    lengths, hit = one_ship(
        SegmentGrid.build(FAR_BOX, 1.0), (0.0, 0.0), heading, others=[(d * np.sin(b), d * np.cos(b))]
    )
    seen = hit == RadarHit.SHIP
    assert seen.any()
    radius = max(CFG.ship_radius_nm, d * np.sin(CFG.min_half_angle * SPACING))
    assert d - radius - 1e-12 <= lengths[seen].min() <= d


def test_ended_ships_are_invisible_and_blind():
    grid = SegmentGrid.build(FAR_BOX, 1.0)
    lengths, hit = one_ship(grid, (0.0, 0.0), 0.0, others=[(0.0, 1.0)], active=[True, False])
    assert (hit == RadarHit.NONE).all()
    assert (lengths == CFG.range_nm).all()
    p = np.array([[[0.0, 0.0], [0.0, 1.0]]])
    lengths, hit, ship = cast_radar(grid, 0, p, np.zeros((1, 2)), np.array([[False, True]]), CFG)
    assert (lengths[0, 0] == CFG.range_nm).all()
    assert (hit[0, 0] == RadarHit.NONE).all()
    assert (hit[0, 1] == RadarHit.NONE).all()  # ship 1 does not see the ended ship 0
    assert (ship == -1).all()


def test_a_ship_hides_the_shore_behind_it_and_each_line_names_the_ship_it_sees():
    shore = np.array([[-10.0, 2.0, 10.0, 2.0]])
    grid = SegmentGrid.build(np.vstack([shore, FAR_BOX]), 0.25)
    lengths, hit = one_ship(grid, (0.0, 0.0), 0.0, others=[(0.0, 1.0)])
    assert hit[0] == RadarHit.SHIP
    assert lengths[0] < 1.0
    assert hit[1] == RadarHit.LAND
    # three ships in a row, north: the middle one (1) sees 0 astern and 2 ahead; the shore's lines see no ship
    p = np.array([[[0.0, 0.0], [0.0, 1.0], [0.0, 1.5]]])
    _, hit, ship = cast_radar(grid, 0, p, np.zeros((1, 3)), np.ones((1, 3), bool), CFG)
    astern = CFG.n_lines // 2  # 18 of 37: 175°, the line nearest astern; the disc at 1 nm spans it
    assert ship[0, 1, 0] == 2
    assert ship[0, 1, astern] == 0
    assert ship[0, 0, 0] == 1
    assert (ship[0][hit[0] != RadarHit.SHIP] == -1).all()


def test_batched_equals_one_env_at_a_time_with_a_chart_per_env():
    charts = [synthetic_channel(500, length_nm=8.0, seed=s) for s in range(3)]
    grids = [SegmentGrid.build(seg, 0.3) for seg, _ in charts]
    grid = SegmentGrid.concat(grids)
    rng = np.random.default_rng(0)
    B, N = 12, 5
    chart_id = rng.integers(0, 3, B)
    x = rng.uniform(0.5, 7.5, (B, N))
    y = np.array([charts[k][1](x[b])[0] for b, k in enumerate(chart_id)])
    pos = np.stack([x, y + rng.uniform(-0.3, 0.3, (B, N))], axis=-1)
    heading = rng.uniform(0, 2 * np.pi, (B, N))
    active = rng.random((B, N)) > 0.2
    lengths, hit, ship = cast_radar(grid, chart_id, pos, heading, active, CFG)
    for b in range(B):
        lb, hb, sb = cast_radar(grids[chart_id[b]], 0, pos[b : b + 1], heading[b : b + 1], active[b : b + 1], CFG)
        np.testing.assert_array_equal(lengths[b], lb[0])
        np.testing.assert_array_equal(hit[b], hb[0])
        np.testing.assert_array_equal(ship[b], sb[0])
    np.testing.assert_array_equal(ship >= 0, hit == RadarHit.SHIP)
