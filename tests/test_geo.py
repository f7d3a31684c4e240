"""Chart loading, projection and geometric queries against hand-computed cases."""

import json

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from pyproj import Geod
from shapely.geometry import box

from marine_marl.errors import ChartError
from marine_marl.geo.chart import Chart
from marine_marl.geo.projection import LocalProjection
from marine_marl.units import NM

GEOD = Geod(ellps="WGS84")


@settings(max_examples=200, deadline=None)
@given(lat0=st.floats(-60, 60), lon0=st.floats(-179, 179), dlat=st.floats(-0.3, 0.3), dlon=st.floats(-0.3, 0.3))
def test_round_trip_within_a_metre(lat0, lon0, dlat, dlon):
    p = LocalProjection(lat0, lon0)
    lon, lat = lon0 + dlon, lat0 + dlat
    back_lon, back_lat = p.to_lonlat(*p.to_local(lon, lat))
    _, _, dist = GEOD.inv(lon, lat, float(back_lon), float(back_lat))
    assert dist < 1.0


@pytest.mark.parametrize(
    "azimuth, expected", [(0, (0.0, 1.0)), (90, (1.0, 0.0)), (180, (0.0, -1.0)), (270, (-1.0, 0.0))]
)
def test_one_nautical_mile_along_each_axis(azimuth, expected):
    # Azimuthal equidistant: the geodesic distance from the origin is exact, and meridians through it run north.
    lat0, lon0 = 32.2, 119.1
    lon, lat, _ = GEOD.fwd(lon0, lat0, azimuth, NM)
    x, y = LocalProjection(lat0, lon0).to_local(lon, lat)
    assert x == pytest.approx(expected[0], abs=1e-6)
    assert y == pytest.approx(expected[1], abs=1e-6)


@pytest.fixture
def island_chart():
    # Open water +-5 nm with a square island [1, 2] x [-0.5, 0.5].
    b = box(-5, -5, 5, 5)
    return Chart(name="t", water=b.difference(box(1, -0.5, 2, 0.5)), box=b, projection=LocalProjection(0, 0))


def test_point_in_water(island_chart):
    assert island_chart.is_water([0.0, 1.5, 4.9, 5.1], [0.0, 0.0, 0.0, 0.0]).tolist() == [True, False, True, False]


@pytest.mark.parametrize(
    "x, y, expected",
    [
        (0.0, 0.0, 1.0),  # facing the island's west side
        (0.5, 1.5, np.hypot(0.5, 1.0)),  # nearest is the island's corner (1, 0.5)
        (4.5, 0.0, 0.5),  # the chart's edge is an obstacle too
        (1.5, 0.0, 0.0),  # on land
    ],
)
def test_distance_to_land(island_chart, x, y, expected):
    assert island_chart.distance_to_land(x, y) == pytest.approx(expected, abs=1e-12)


def test_segments_are_the_shore_and_the_edge(island_chart):
    seg = island_chart.segments
    lengths = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1])
    assert seg.shape == (8, 4)
    assert lengths.sum() == pytest.approx(40.0 + 4.0)


def test_segment_clear(island_chart):
    assert island_chart.segment_clear((0, -2), (3, -2))
    assert not island_chart.segment_clear((0, 0), (3, 0))
    assert island_chart.segment_clearance((0, -2), (3, -2)) == pytest.approx(1.5)  # to the island's south side
    assert island_chart.segment_clearance((0, 0), (3, 0)) == 0.0


def _feature(level, ring):
    return {
        "type": "Feature",
        "properties": {"level": level, "kind": "land" if level % 2 else "water"},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }


def _square(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]


def test_gshhg_levels_nest(tmp_path):
    # Land (1) holding a lake (2) holding an island (3), at the equator: 0.01 deg ~ 0.6 nm.
    doc = {
        "type": "FeatureCollection",
        "bbox": [0.0, 0.0, 0.2, 0.2],
        "features": [
            _feature(1, _square(0.05, 0.0, 0.2, 0.2)),
            _feature(2, _square(0.08, 0.05, 0.17, 0.15)),
            _feature(3, _square(0.11, 0.08, 0.14, 0.12)),
        ],
    }
    path = tmp_path / "c.geojson"
    path.write_text(json.dumps(doc))
    chart = Chart.from_geojson(path, origin=(0.1, 0.1))
    lon = np.array([0.02, 0.06, 0.09, 0.125])  # sea, land, lake, island in the lake
    x, y = chart.projection.to_local(lon, np.full(4, 0.1))
    assert chart.is_water(x, y).tolist() == [True, False, True, False]


def test_real_chart_nanjing_river_is_water():
    # Mid-river in the GSHHG river polygon east of Nanjing, and a point in the city, south of the river.
    chart = Chart.from_geojson("maps/nanjing_zhenjiang.geojson", origin=(32.1, 118.9))
    x, y = chart.projection.to_local(np.array([118.998, 118.704]), np.array([32.205, 32.033]))
    assert chart.is_water(x, y).tolist() == [True, False]
    assert shapely.is_valid(chart.water)


@pytest.mark.parametrize(
    "content, key",
    [
        ("{not json", None),
        ('{"type": "Feature"}', "type"),
        ('{"type": "FeatureCollection", "features": []}', "features"),
        (
            (
                '{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, '
                '"geometry": {"type": "Polygon", "coordinates": [[[0,0],[1,0],[1,1],[0,0]]]}}]}'
            ),
            "level",
        ),
        (
            (
                '{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"level": 1}, '
                '"geometry": {"type": "Polygon", "coordinates": "oops"}}]}'
            ),
            "features",
        ),
    ],
)
def test_malformed_geojson_is_a_clear_error(tmp_path, content, key):
    path = tmp_path / "bad.geojson"
    path.write_text(content)
    with pytest.raises(ChartError) as e:
        Chart.from_geojson(path, origin=(0, 0))
    assert str(path) in str(e.value)
    if key:
        assert key in str(e.value)


def test_missing_map_file(tmp_path):
    with pytest.raises(ChartError, match="not found"):
        Chart.from_geojson(tmp_path / "nope.geojson", origin=(0, 0))


def test_segment_grid_is_built_once_per_cell_size(island_chart):
    g = island_chart.segment_grid(0.5)
    assert island_chart.segment_grid(0.5) is g
    assert island_chart.segment_grid(1.0) is not g
    assert np.array_equal(g.segments, island_chart.segments)
