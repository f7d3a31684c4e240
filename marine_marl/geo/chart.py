"""A chart in the local plane: navigable water, land, and the coastline as flat segments for ray casts.

Charts are GeoJSON FeatureCollections (maps/README.md) of GSHHG polygons with a ``level`` property. Navigable water is
built the GSHHG way: start from the chart's box (the sea), then apply the polygons in increasing level, odd levels
(land, islands in lakes) taking water away and even levels (lakes and rivers, ponds on islands) giving it back. The box
edge bounds the world, so it is an obstacle like any shore.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import shapely
import shapely.geometry
from shapely.geometry import box as shapely_box

from marine_marl.errors import ChartError, InputError, read_text_file
from marine_marl.geo.projection import LocalProjection

MAX_CHART_BYTES = 64_000_000  # the shipped charts are 3-140 KB
GSHHG_LEVELS = (1, 2, 3, 4)  # land, lake, island in a lake, pond on such an island (maps/README.md)


def _not_a_number(constant: str):
    raise ValueError(f"{constant} is not a number GeoJSON allows")


def _is_number(v) -> bool:
    """A finite JSON number: true and false are not (Python counts them as ints); an int of any size is."""
    return type(v) is int or (type(v) is float and math.isfinite(v))


def _read_feature(feature, file: str, key: str) -> tuple[int, shapely.Geometry]:
    """(level, geometry) of a chart feature; ChartError at ``key`` (``features[3]``) and below when it is not a
    Polygon or MultiPolygon of lon/lat positions with a GSHHG level."""

    def refuse(problem, sub=""):
        raise ChartError(problem, file=file, key=key + sub)

    if not isinstance(feature, dict) or feature.get("type") != "Feature":
        refuse("expected a GeoJSON Feature, {type: Feature, properties: ..., geometry: ...}")
    properties = feature.get("properties")
    level = properties.get("level") if isinstance(properties, dict) else None
    if type(level) is not int or level not in GSHHG_LEVELS:
        refuse(
            f"every feature needs an integer 'level' property (GSHHG level: 1 land, 2 lake, 3 island in a lake, "
            f"4 pond on such an island), got {level!r}",
            ".properties.level",
        )
    geometry = feature.get("geometry")
    kind = geometry.get("type") if isinstance(geometry, dict) else None
    if kind not in ("Polygon", "MultiPolygon"):
        refuse(f"every feature must be a Polygon or MultiPolygon, got {kind!r}", ".geometry.type")
    coords = geometry.get("coordinates")
    polygons = [coords] if kind == "Polygon" else coords
    if not isinstance(polygons, list) or not all(isinstance(rings, list) for rings in polygons):
        refuse(f"a {kind}'s coordinates must be lists of rings", ".geometry.coordinates")
    for rings in polygons:
        for ring in rings:
            if not isinstance(ring, list) or len(ring) < 4:
                refuse("every ring needs at least 4 [lon, lat] positions, the last the first", ".geometry.coordinates")
            for p in ring:
                if not (isinstance(p, list) and len(p) in (2, 3) and all(map(_is_number, p))):
                    refuse(f"a position must be [lon, lat] in finite numbers, got {p!r}", ".geometry.coordinates")
                if not (-180.0 <= p[0] <= 180.0 and -90.0 <= p[1] <= 90.0):
                    refuse(
                        f"[lon, lat] {p!r} is off the globe: lon within ±180, lat within ±90", ".geometry.coordinates"
                    )
    try:
        geom = shapely.geometry.shape(geometry)
    except (ValueError, TypeError, shapely.errors.GEOSException) as e:
        refuse(f"malformed GeoJSON geometry: {e}", ".geometry")
    return level, _polygonal(geom)


def _polygonal(geom: shapely.Geometry) -> shapely.Geometry:
    """``geom``, made valid where it is not: GEOS cannot overlay a self-intersecting ring (a bow-tie where a coast
    was clipped or hand-drawn), and make_valid reads it as the areas it outlines (a bow-tie: two triangles). Lines and
    points a collapsed ring leaves have no area and are dropped. A valid geometry is kept as it is."""
    if shapely.is_valid(geom):
        return geom
    parts = shapely.get_parts(shapely.get_parts(shapely.make_valid(geom)))
    return shapely.union_all(parts[shapely.get_type_id(parts) == shapely.GeometryType.POLYGON])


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
        """Read a chart file and project it to the local plane at ``origin`` = (lat, lon). ChartError naming the file
        and the key for a file that is missing, too large, not UTF-8 or JSON, or not a chart as maps/README.md has it:
        polygons of GSHHG levels 1-4 with finite lon/lat coordinates within their ranges."""
        path = Path(path)
        file = str(path)
        if not path.is_file():
            raise ChartError("map file not found", file=file)
        try:
            text = read_text_file(path, "chart file", MAX_CHART_BYTES)
        except InputError as e:
            raise ChartError(e.problem, file=file, line=e.line) from None
        try:
            doc = json.loads(text, parse_constant=_not_a_number)
        except ValueError as e:  # JSONDecodeError, NaN and Infinity, an integer of over 4,300 digits
            raise ChartError(f"not valid JSON: {e}", file=file) from None
        except RecursionError:
            raise ChartError("not valid JSON: arrays or objects nested too deep", file=file) from None
        if not isinstance(doc, dict) or doc.get("type") != "FeatureCollection":
            raise ChartError("expected a GeoJSON FeatureCollection", file=file, key="type")
        name = doc.get("name", path.stem)
        if not isinstance(name, str):
            raise ChartError(f"must be text, got {name!r}", file=file, key="name")
        features = doc.get("features")
        if not isinstance(features, list) or not features:
            raise ChartError("a FeatureCollection with at least one feature is needed", file=file, key="features")
        levels, geoms = zip(*(_read_feature(f, file, f"features[{i}]") for i, f in enumerate(features)))
        levels, geoms = np.array(levels), np.array(geoms, dtype=object)
        bbox = doc["bbox"] if "bbox" in doc else list(shapely.total_bounds(geoms))
        if "bbox" in doc and not (isinstance(bbox, list) and len(bbox) == 4 and all(map(_is_number, bbox))):
            raise ChartError(
                f"must be [lon_min, lat_min, lon_max, lat_max] in finite numbers, got {bbox!r}", file=file, key="bbox"
            )
        if not (-180.0 <= bbox[0] < bbox[2] <= 180.0 and -90.0 <= bbox[1] < bbox[3] <= 90.0):
            raise ChartError(
                f"must be [lon_min, lat_min, lon_max, lat_max], min below max, lon within ±180, lat within "
                f"±90; got {bbox!r}",
                file=file,
                key="bbox",
            )

        proj = LocalProjection(*origin)

        def to_local(geom):
            return shapely.transform(geom, lambda xy: np.column_stack(proj.to_local(xy[:, 0], xy[:, 1])))

        try:
            box_ll = shapely.segmentize(shapely_box(*bbox), 0.005)  # densify: the box edge bends in the local plane
            box = to_local(box_ll)
            water = box
            for level in sorted(set(levels.tolist())):
                layer = to_local(shapely.make_valid(shapely.union_all(geoms[levels == level])))
                water = water.difference(layer) if level % 2 == 1 else water.union(layer.intersection(box))
            water = shapely.make_valid(water)
        except shapely.errors.GEOSException as e:
            raise ChartError(f"its polygons cannot be combined into a chart: {e}", file=file, key="features") from None
        return cls(name=name, water=water, box=box, projection=proj, source=file)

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
