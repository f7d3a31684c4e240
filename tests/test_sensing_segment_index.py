"""The segment grid: buckets complete and exact, clearances, and the nearest-distance query against brute force."""

import numpy as np
from synthetic import synthetic_channel

from marine_marl.geo.segment_index import SegmentGrid, _chessboard_clearance, _segment_touches_box, track_is_clear


def test_buckets_hold_exactly_the_segments_that_touch_each_cell():
    rng = np.random.default_rng(1)
    seg = np.column_stack([rng.uniform(-3, 3, (200, 2)), rng.uniform(-3, 3, (200, 2))])
    g = SegmentGrid.build(seg, 0.7)
    assert np.all(np.diff(g.cell_start) >= 0)
    assert g.cell_start[-1] == len(g.cell_items)
    np.testing.assert_array_equal(g.cell_segments, seg[g.cell_items])
    nx, ny = int(g.nx[0]), int(g.ny[0])
    for cell in range(nx * ny):
        lo = g.origin[0] + np.array([cell % nx, cell // nx]) * 0.7
        touching = np.nonzero(_segment_touches_box(seg, lo[None] - 1e-9, lo[None] + 0.7 + 1e-9))[0]
        bucket = g.cell_items[g.cell_start[cell] : g.cell_start[cell + 1]]
        assert set(bucket) == set(touching)


def test_a_segment_on_a_cell_edge_is_in_both_cells():
    g = SegmentGrid.build(np.array([[0.0, 0.0, 2.0, 0.0], [0.0, 1.0, 2.0, 1.0], [1.0, 0.0, 1.0, 1.0]]), 0.5)
    # The vertical segment x = 1 lies on the boundary between cell columns 1 and 2.
    cols = {
        int(c % g.nx[0]) for c in range(g.nx[0] * g.ny[0]) if 2 in g.cell_items[g.cell_start[c] : g.cell_start[c + 1]]
    }
    assert cols == {1, 2}


def test_nearest_distance_equals_brute_force():
    seg, _ = synthetic_channel(400, length_nm=6.0, seed=5)
    g = SegmentGrid.concat([SegmentGrid.build(seg, 0.2), SegmentGrid.build(seg + 0.1, 0.2)])
    rng = np.random.default_rng(6)
    pos = np.stack([rng.uniform(0, 6, (2, 50)), rng.uniform(-2, 2, (2, 50))], axis=-1)
    active = np.ones((2, 50), bool)
    active[0, 0] = False
    got = g.nearest_distance(np.array([0, 1]), pos, active, 0.3)
    for b, s in enumerate((seg, seg + 0.1)):
        a, e = s[:, :2], s[:, 2:] - s[:, :2]
        u = np.clip(np.einsum("psk,sk->ps", pos[b][:, None] - a, e) / (e * e).sum(-1), 0, 1)
        want = np.minimum(np.linalg.norm(a + u[..., None] * e - pos[b][:, None], axis=-1).min(-1), 0.3)
        want[~active[b]] = 0.3
        np.testing.assert_allclose(got[b], want, atol=1e-12)


def test_track_clearance_equals_the_exact_distance_to_the_segments():
    import shapely

    seg, _ = synthetic_channel(400, length_nm=6.0, seed=5)
    g = SegmentGrid.build(seg, 0.2)
    land = shapely.MultiLineString([s.reshape(2, 2) for s in seg])
    rng = np.random.default_rng(9)
    clear = 0
    for _ in range(300):
        a, b = rng.uniform((0, -2), (6, 2)), rng.uniform((0, -2), (6, 2))
        c = rng.uniform(0.0, 0.3)
        want = shapely.LineString([a, b]).distance(land) > c
        clear += want
        assert track_is_clear(g.kernel_args(), 0, *a, *b, c) == want
    assert 0 < clear < 300  # both answers were tested


def test_clearance_is_the_chessboard_distance_to_a_non_empty_cell():
    rng = np.random.default_rng(8)
    occupied = rng.random((9, 13)) < 0.08
    got = _chessboard_clearance(occupied)
    iy, ix = np.nonzero(occupied)
    for y in range(9):
        for x in range(13):
            assert got[y, x] == np.maximum(abs(iy - y), abs(ix - x)).min()
    assert (_chessboard_clearance(np.zeros((3, 4), bool)) == 7).all()


def test_concatenated_charts_keep_their_own_cells():
    a = SegmentGrid.build(np.array([[-1.0, 1.0, 1.0, 1.0]]), 0.25)
    b = SegmentGrid.build(np.array([[-1.0, 3.0, 1.0, 3.0], [-1.0, 0.5, -0.5, 0.5]]), 0.4)
    g = SegmentGrid.concat([a, b])
    assert g.n_charts == 2
    assert len(g.cell_start) == len(a.cell_start) + len(b.cell_start) - 1
    np.testing.assert_array_equal(g.cell_base, [0, len(a.cell_start) - 1])
    np.testing.assert_array_equal(g.segments[g.cell_items], g.cell_segments)
    np.testing.assert_array_equal(g.cell_clearance, np.concatenate([a.cell_clearance, b.cell_clearance]))
    d = g.nearest_distance(np.array([0, 1]), np.array([[[0.0, 0.0]], [[0.0, 0.0]]]), np.ones((2, 1), bool), 5.0)
    np.testing.assert_allclose(d, [[1.0], [np.hypot(0.5, 0.5)]])


def test_an_empty_chart_is_nowhere_near():
    g = SegmentGrid.build(np.zeros((0, 4)), 0.5)
    assert g.nearest_distance(np.zeros(1, int), np.zeros((1, 1, 2)), np.ones((1, 1), bool), 1.0)[0, 0] == 1.0
