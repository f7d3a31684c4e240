"""A chart in the local plane: navigable water, land, and the coastline as flat segments for ray casts.

Charts are GeoJSON FeatureCollections (maps/README.md) of GSHHG polygons with a ``level`` property. Navigable water is
built the GSHHG way: start from the chart's box (the sea), then apply the polygons in increasing level, odd levels
(land, islands in lakes) taking water away and even levels (lakes and rivers, ponds on islands) giving it back. The box
edge bounds the world, so it is an obstacle like any shore.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import geopandas as gpd
import numpy as np
import shapely
from shapely.geometry import box as shapely_box

from marine_marl.errors import ChartError
from marine_marl.geo.projection import LocalProjection


def _boundary_segments(geom) -> np.ndarray:
    """All edges of the rings of a (multi)polygon as an (S, 4) array [x0, y0, x1, y1]."""
    rings = shapely.get_rings(shapely.get_parts(geom))
    parts = []
    for ring in rings:
        xy = shapely.get_coordinates(ring)
        parts.append(np.hstack([xy[:-1], xy[1:]]))
    if not parts:
        return np.zeros((0, 4))
    return np.ascontiguousarray(np.vstack(parts), dtype=np.float64)


@dataclass(eq=False)
class Chart:
    """Navigable water and obstacles in nautical miles (x east, y north)."""

    name: str
    water: shapely.Geometry
    box: shapely.Geometry
    projection: LocalProjection
    source: str | None = None
    # what is built from the chart once and kept with it (segment grids, eroded water, route grids, goal samplers)
    _derived: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        shapely.prepare(self.water)

    # --- construction -------------------------------------------------------------------------------------------
    @classmethod
    def open_water(cls, half_width_nm: float, origin: tuple[float, float] = (0.0, 0.0)) -> Chart:
        """A square of open water centred on the origin; only its edge is an obstacle."""
        b = shapely_box(-half_width_nm, -half_width_nm, half_width_nm, half_width_nm)
        return cls(name="open_water", water=b, box=b, projection=LocalProjection(*origin))

    @classmethod
    def from_geojson(cls, path: str | Path, origin: tuple[float, float]) -> Chart:
        """Read a chart file and project it to the local plane at ``origin`` = (lat, lon)."""
        path = Path(path)
        if not path.is_file():
            raise ChartError("map file not found", file=str(path))
        try:
            doc = json.loads(path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise ChartError(f"not valid JSON: {e}", file=str(path)) from None
        if not isinstance(doc, dict) or doc.get("type") != "FeatureCollection":
            raise ChartError("expected a GeoJSON FeatureCollection", file=str(path), key="type")
        features = doc.get("features")
        if not isinstance(features, list) or not features:
            raise ChartError("a FeatureCollection with at least one feature is needed", file=str(path), key="features")
        try:
            gdf = gpd.GeoDataFrame.from_features(features, crs="EPSG:4326")
        except (ValueError, TypeError, KeyError, AttributeError, IndexError, shapely.errors.GEOSException) as e:
            raise ChartError(f"malformed GeoJSON feature: {e}", file=str(path), key="features") from None
        if "level" not in gdf.columns or gdf["level"].isna().any():
            raise ChartError(
                "every feature needs an integer 'level' property (GSHHG level)",
                file=str(path),
                key="features[].properties.level",
            )
        if gdf.geometry.isna().any() or not gdf.geom_type.isin(["Polygon", "MultiPolygon"]).all():
            raise ChartError(
                "every feature must be a Polygon or MultiPolygon", file=str(path), key="features[].geometry"
            )
        bbox = doc.get("bbox", list(gdf.total_bounds))
        if not (isinstance(bbox, list) and len(bbox) == 4 and bbox[0] < bbox[2] and bbox[1] < bbox[3]):
            raise ChartError("bbox must be [lon_min, lat_min, lon_max, lat_max]", file=str(path), key="bbox")

        proj = LocalProjection(*origin)

        def to_local(geom):
            return shapely.transform(geom, lambda xy: np.column_stack(proj.to_local(xy[:, 0], xy[:, 1])))

        box_ll = shapely.segmentize(shapely_box(*bbox), 0.005)  # densify: the box edge bends in the local plane
        box = to_local(box_ll)
        water = box
        for level in sorted(gdf["level"].astype(int).unique()):
            layer = to_local(shapely.make_valid(shapely.union_all(gdf.geometry[gdf["level"] == level].values)))
            water = water.difference(layer) if level % 2 == 1 else water.union(layer.intersection(box))
        water = shapely.make_valid(water)
        return cls(name=doc.get("name", path.stem), water=water, box=box, projection=proj, source=str(path))

    # --- queries --------------------------------------------------------------------------------------------------
    @cached_property
    def land(self) -> shapely.Geometry:
        """Everything inside the box that is not navigable water."""
        return self.box.difference(self.water)

    @cached_property
    def land_polygons(self) -> list[shapely.Polygon]:
        return [p for p in shapely.get_parts(self.land) if isinstance(p, shapely.Polygon) and not p.is_empty]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the chart's box, nm."""
        return tuple(self.box.bounds)

    @cached_property
    def _shore(self) -> shapely.Geometry:
        return self.water.boundary

    def is_water(self, x, y) -> np.ndarray:
        """True where (x, y) nm lies strictly inside navigable water."""
        return shapely.contains_xy(self.water, np.asarray(x, float), np.asarray(y, float))

    def distance_to_land(self, x, y) -> np.ndarray:
        """Distance in nm from (x, y) to the nearest land or chart edge; 0 on land."""
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        d = shapely.distance(shapely.points(x, y), self._shore)
        return np.where(self.is_water(x, y), d, 0.0)

    def segment_clear(self, a, b) -> bool:
        """True when the straight segment a->b (nm) stays in navigable water."""
        return bool(shapely.covers(self.water, shapely.LineString([a, b])))

    def segment_clearance(self, a, b) -> float:
        """The least distance (nm) from the straight segment a->b to land or the chart edge; 0 if it crosses land."""
        line = shapely.LineString([a, b])
        return float(shapely.distance(line, self._shore)) if shapely.covers(self.water, line) else 0.0

    @cached_property
    def segments(self) -> np.ndarray:
        """Every obstacle edge (shores and the box edge facing water) as an (S, 4) float64 array, nm."""
        return _boundary_segments(self.water)

    def derived(self, key: Hashable, make: Callable[[], object]):
        """``make()``, built on the first call with ``key`` and kept with the chart: a chart does not change once
        built, so neither does what is derived from it."""
        if key not in self._derived:
            self._derived[key] = make()
        return self._derived[key]

    def segment_grid(self, cell_nm: float):
        """The segments bucketed in a uniform grid of ``cell_nm`` cells, for ray casts and distance queries (built
        once per cell size)."""
        from marine_marl.geo.segment_index import SegmentGrid

        return self.derived(("segment_grid", cell_nm), lambda: SegmentGrid.build(self.segments, cell_nm))

    def eroded(self, clearance_nm: float) -> shapely.Geometry:
        """The points at least ``clearance_nm`` from land or the chart edge (the water eroded by it), prepared for
        fast queries; built once per clearance."""

        def make():
            g = self.water.buffer(-clearance_nm)
            shapely.prepare(g)
            return g

        return self.derived(("eroded", round(clearance_nm, 9)), make)

    @property
    def n_vertices(self) -> int:
        return int(shapely.get_num_coordinates(self.water))
