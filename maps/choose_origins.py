"""Choose the chart origin (lat, lon) of each Table 4-6 scenario (docs/model.md, "Charts").

Run with ``python maps/choose_origins.py`` (no arguments).  It reads the committed GeoJSON charts,
rebuilds the navigable water with the loader's rule (start from the chart box; in increasing GSHHG
level, odd levels subtract land, even levels add water) and searches for the origin of the local
azimuthal equidistant plane (``+proj=aeqd +lat_0=LAT +lon_0=LON +datum=WGS84``, x east, y north, in
nautical miles) in which the ships of each table are placed.

Constraints (all distances in nautical miles, "clearance" = distance to the boundary of the navigable
water, so land and the chart box edge both count as obstacles):

1. every start and goal lies in navigable water with clearance > ``CLEARANCE_NM`` (0.25);
2. every straight start->goal segment lies in navigable water, with clearance > ``CLEARANCE_NM`` as
   well (a ship running its nominal route must not be in collision with land).
   ``CLEARANCE_NM`` is the collision distance d_collision (0.136, Table 2) plus a margin of 0.114 nm
   (211 m, 30 ship lengths): under Table 2's wind and waves, and while avoiding, ships leave their
   nominal lines by tens of metres, and a route that grazes d_collision would make a grounding of a
   correct manoeuvre. Feasible origins with this margin exist in all three regions; at the bare
   0.136 nm the search puts routes within 9 m of the collision distance;
3. all starts and goals lie in one connected piece of water (no ship in a separate lake).

Score (maximised among feasible origins): the length of real shoreline (land-water boundary, the chart
box edge excluded) within ``SCORE_RADIUS_NM`` (1 nm) of any route: the more coast near the routes, the
more restricted the waters.

Search: every candidate origin is handled in one fixed aeqd plane centred on the chart box, where a
signed-clearance raster is precomputed; a candidate's ship positions are mapped into that plane with
the local Jacobian of the projection at the candidate (a rotation by the meridian convergence, to
within metres).  A coarse grid over the whole box is followed by a fine grid around the best
candidates; the best fine candidates are then checked exactly, in their own aeqd plane, with shapely,
at the origin rounded to 5 decimals, and the highest exact score wins.  Everything is deterministic.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyproj
import shapely
from shapely.geometry import LineString, MultiPolygon, Point, Polygon, box, shape

HERE = Path(__file__).resolve().parent
NM = 1852.0
COLLISION_NM = 0.136  # d_collision, Table 2
CLEARANCE_NM = 0.25  # d_collision plus a margin for drift and manoeuvres (see the docstring)
SCORE_RADIUS_NM = 1.0
RASTER_NM = 0.02  # signed-clearance raster spacing
ROUTE_STEP_NM = 0.02  # spacing of route samples in the search
COARSE_STRIDE, FINE_NM = 2, 0.005  # coarse grid = every 2nd raster node (0.04 nm); fine step
COARSE_SLACK_NM = 0.04  # tolerance of the coarse pass (raster and grid errors)
SEARCH_MARGIN_NM = 0.005  # the fine pass asks this much more than the exact constraints
N_SEEDS, FINE_HALF_WIDTH_NM, N_EXACT = 12, 0.06, 40
DECIMALS = 5

# (start, goal) in nm, USV first.
SCENARIOS: dict[str, dict[str, tuple[tuple[float, float], tuple[float, float]]]] = {
    "nanjing_zhenjiang": {  # Table 4
        "USV": ((-1.82, -1.31), (0.64, 1.15)),
        "TS1": ((-1.5, -0.4), (-1.0, 0.05)),
        "TS2": ((0.0, 0.0), (0.5, 0.6)),
        "TS3": ((-1.2, 0.9), (-0.6, -0.05)),
        "TS4": ((-0.4, 0.9), (0.2, 1.4)),
    },
    "quanzhou": {  # Table 5
        "USV": ((1.5, -1.7), (2.3, 3.9)),
        "TS1": ((3.0, -2.0), (1.7, -0.1)),
        "TS2": ((1.0, 0.0), (2.3, 1.3)),
        "TS3": ((1.0, 1.0), (2.2, 3.1)),
        "TS4": ((2.0, 1.0), (1.0, -1.0)),
        "TS5": ((1.0, 3.0), (1.4, 1.0)),
    },
    "zhanjiang": {  # Table 6
        "USV": ((1.32, -4.0), (3.64, 4.57)),
        "TS1": ((0.27, -3.33), (-0.63, -2.32)),
        "TS2": ((0.0, -0.63), (1.58, 2.48)),
        "TS3": ((4.0, 0.0), (-0.67, -0.55)),
        "TS4": ((2.65, 1.34), (-1.59, -0.81)),
        "TS5": ((-1.33, 1.34), (-1.33, 0.0)),
        "TS6": ((4.0, 4.22), (2.66, 3.0)),
    },
}


def aeqd(lat: float, lon: float) -> pyproj.Transformer:
    crs = f"+proj=aeqd +lat_0={lat!r} +lon_0={lon!r} +datum=WGS84 +units=m"
    return pyproj.Transformer.from_crs("EPSG:4326", crs, always_xy=True)


def load_chart(name: str):
    """(navigable water, chart box) in lon/lat, by the loader's level rule."""
    fc = json.loads((HERE / f"{name}.geojson").read_text())
    water = box(*fc["bbox"])
    levels = sorted({f["properties"]["level"] for f in fc["features"]})
    for level in levels:
        merged = shapely.union_all([shape(f["geometry"]) for f in fc["features"] if f["properties"]["level"] == level])
        water = water.difference(merged) if level % 2 else water.union(merged)
    return water, box(*fc["bbox"])


def to_plane(geom, transformer: pyproj.Transformer):
    def fn(xy):
        x, y = transformer.transform(xy[:, 0], xy[:, 1])
        return np.column_stack([x, y]) / NM

    return shapely.transform(geom, fn)


def polygons(geom) -> list[Polygon]:
    return list(geom.geoms) if isinstance(geom, MultiPolygon) else [geom] if isinstance(geom, Polygon) else []


def boundary_segments(water) -> np.ndarray:
    segs = []
    for poly in polygons(water):
        for ring in [poly.exterior, *poly.interiors]:
            c = np.asarray(ring.coords)
            segs.append(np.stack([c[:-1], c[1:]], axis=1))
    return np.concatenate(segs)


def shoreline(water, chart_box):
    """Land-water boundary without the chart box edge."""
    return shapely.difference(water.boundary, chart_box.exterior)


@dataclass
class Raster:
    x0: float
    y0: float
    h: float
    s: np.ndarray  # signed clearance (nm), rows = y

    def sample(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinear interpolation; outside the raster counts as land."""
        fx = (x - self.x0) / self.h
        fy = (y - self.y0) / self.h
        ix = np.floor(fx).astype(np.int64)
        iy = np.floor(fy).astype(np.int64)
        ny, nx = self.s.shape
        ok = (ix >= 0) & (iy >= 0) & (ix < nx - 1) & (iy < ny - 1)
        ix = np.clip(ix, 0, nx - 2)
        iy = np.clip(iy, 0, ny - 2)
        tx, ty = fx - ix, fy - iy
        s = self.s
        v = (
            (1 - tx) * (1 - ty) * s[iy, ix]
            + tx * (1 - ty) * s[iy, ix + 1]
            + (1 - tx) * ty * s[iy + 1, ix]
            + tx * ty * s[iy + 1, ix + 1]
        )
        return np.where(ok, v, -1.0)


def signed_clearance_raster(water_c, h: float, clamp: float = 1.0) -> Raster:
    x0, y0, x1, y1 = water_c.bounds
    x0, y0 = x0 - 2 * h, y0 - 2 * h
    nx = math.ceil((x1 + 2 * h - x0) / h) + 1
    ny = math.ceil((y1 + 2 * h - y0) / h) + 1
    xs = x0 + h * np.arange(nx)
    ys = y0 + h * np.arange(ny)
    gx, gy = np.meshgrid(xs, ys)
    inside = shapely.contains_xy(water_c, gx, gy)
    # Land cells next to water need their (negative) distance for the interpolation.
    near = np.zeros_like(inside)
    near[1:, :] |= inside[:-1, :]
    near[:-1, :] |= inside[1:, :]
    near[:, 1:] |= inside[:, :-1]
    near[:, :-1] |= inside[:, 1:]
    need = inside | near
    tree = shapely.STRtree(shapely.linestrings(boundary_segments(water_c)))
    pts = shapely.points(gx[need], gy[need])
    (idx_pt, _), dist = tree.query_nearest(pts, max_distance=clamp, return_distance=True, all_matches=False)
    d = np.full(pts.shape, clamp)
    d[idx_pt] = dist
    s = np.full(inside.shape, -clamp)
    s[need] = np.where(inside[need], d, -d)
    return Raster(x0, y0, h, s)


class Region:
    """Everything the search needs for one chart."""

    def __init__(self, name: str):
        self.name = name
        self.ships = SCENARIOS[name]
        self.water, self.chart_box = load_chart(name)
        lon0, lat0, lon1, lat1 = self.chart_box.bounds
        self.center = ((lat0 + lat1) / 2, (lon0 + lon1) / 2)
        self.tc = aeqd(*self.center)
        self.water_c = to_plane(self.water, self.tc)
        self.box_c = to_plane(self.chart_box, self.tc)
        self.raster = signed_clearance_raster(self.water_c, RASTER_NM)
        # Ship geometry in the scenario (origin) plane.
        se = np.array([p for pair in self.ships.values() for p in pair], dtype=float)
        self.endpoints = se  # (2 * n_ships, 2)
        route_pts = []
        for start, goal in self.ships.values():
            a, b = np.asarray(start), np.asarray(goal)
            n = max(2, math.ceil(float(np.linalg.norm(b - a)) / ROUTE_STEP_NM) + 1)
            t = np.linspace(0.0, 1.0, n)[:, None]
            route_pts.append(a + t * (b - a))
        self.route_sample_sets = route_pts
        self.route_samples = np.concatenate(route_pts)
        self.routes = [LineString([s, g]) for s, g in self.ships.values()]
        self.score_zone = shapely.union_all([r.buffer(SCORE_RADIUS_NM, quad_segs=32) for r in self.routes])
        shapely.prepare(self.score_zone)
        self.zone_radius = float(np.max(np.hypot(*np.asarray(self.score_zone.exterior.coords).T)))
        # Shoreline cut into short pieces (midpoint, length) for the approximate score.
        coast = shapely.segmentize(shoreline(self.water_c, self.box_c), ROUTE_STEP_NM)
        segs = []
        for line in getattr(coast, "geoms", [coast]):
            c = np.asarray(line.coords)
            if len(c) > 1:
                segs.append(np.stack([c[:-1], c[1:]], axis=1))
        segs = np.concatenate(segs)
        self.coast_mid = segs.mean(axis=1)
        self.coast_len = np.hypot(*(segs[:, 1] - segs[:, 0]).T)

    # -- candidate handling in the centre plane --------------------------------------------------------
    def candidates(self, cx: np.ndarray, cy: np.ndarray, with_mask: bool = False):
        """Keep candidates inside the chart box; return (cx, cy, lat, lon, J) with J (n, 2, 2)."""
        lon, lat = self.tc.transform(cx * NM, cy * NM, direction="INVERSE")
        lon0, lat0, lon1, lat1 = self.chart_box.bounds
        keep = (lon >= lon0) & (lon <= lon1) & (lat >= lat0) & (lat <= lat1)
        cx, cy, lon, lat = cx[keep], cy[keep], lon[keep], lat[keep]
        out = (cx, cy, lat, lon, self.jacobian(lat, lon))
        return (*out, keep) if with_mask else out

    def coarse_score(self) -> np.ndarray:
        """Approximate score for an origin at every raster node, by FFT correlation.

        Shoreline length is binned onto the raster nodes and correlated with the score zone
        rasterised around the origin; the small rotation between planes is neglected here.
        """
        ras = self.raster
        ny, nx = ras.s.shape
        h = ras.h
        dens = np.zeros((ny, nx))
        jx = np.clip(np.rint((self.coast_mid[:, 0] - ras.x0) / h).astype(np.int64), 0, nx - 1)
        jy = np.clip(np.rint((self.coast_mid[:, 1] - ras.y0) / h).astype(np.int64), 0, ny - 1)
        np.add.at(dens, (jy, jx), self.coast_len)
        zx0, zy0, zx1, zy1 = self.score_zone.bounds
        kx0, ky0 = math.floor(zx0 / h), math.floor(zy0 / h)
        kx = np.arange(kx0, math.ceil(zx1 / h) + 1)
        ky = np.arange(ky0, math.ceil(zy1 / h) + 1)
        gx, gy = np.meshgrid(kx * h, ky * h)
        zone = shapely.contains_xy(self.score_zone, gx, gy).astype(float)
        shape_ = (ny + zone.shape[0], nx + zone.shape[1])
        corr = np.fft.irfft2(np.fft.rfft2(dens, shape_) * np.conj(np.fft.rfft2(zone, shape_)), shape_)
        rows = (np.arange(ny) + ky0) % shape_[0]
        cols = (np.arange(nx) + kx0) % shape_[1]
        return np.round(corr[np.ix_(rows, cols)], 9)

    def jacobian(self, lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
        """d(centre plane)/d(origin plane) at the origin: columns = images of unit east and north."""
        a, f = 6378137.0, 1 / 298.257223563
        e2 = f * (2 - f)
        phi = np.radians(lat)
        w = 1 - e2 * np.sin(phi) ** 2
        n_rad = a / np.sqrt(w)
        m_rad = a * (1 - e2) / w**1.5
        step = 50.0  # metres
        dlon = np.degrees(step / (n_rad * np.cos(phi)))
        dlat = np.degrees(step / m_rad)
        ex1, ey1 = self.tc.transform(lon + dlon, lat)
        ex0, ey0 = self.tc.transform(lon - dlon, lat)
        nx1, ny1 = self.tc.transform(lon, lat + dlat)
        nx0, ny0 = self.tc.transform(lon, lat - dlat)
        j = np.empty((lat.size, 2, 2))
        j[:, 0, 0] = (ex1 - ex0) / (2 * step)
        j[:, 1, 0] = (ey1 - ey0) / (2 * step)
        j[:, 0, 1] = (nx1 - nx0) / (2 * step)
        j[:, 1, 1] = (ny1 - ny0) / (2 * step)
        return j

    def _min_clearance(self, cx, cy, jac, pts: np.ndarray, chunk: int = 400_000) -> np.ndarray:
        out = np.empty(cx.size)
        per = max(1, chunk // len(pts))
        for i in range(0, cx.size, per):
            sl = slice(i, i + per)
            x = cx[sl, None] + jac[sl, 0, 0, None] * pts[None, :, 0] + jac[sl, 0, 1, None] * pts[None, :, 1]
            y = cy[sl, None] + jac[sl, 1, 0, None] * pts[None, :, 0] + jac[sl, 1, 1, None] * pts[None, :, 1]
            out[sl] = self.raster.sample(x, y).min(axis=1)
        return out

    def feasible(self, cx, cy, jac, slack: float) -> np.ndarray:
        """Approximate constraints 1-2 on the raster, cheapest filters first."""
        ok = np.ones(cx.size, dtype=bool)
        for p in self.endpoints:
            idx = np.flatnonzero(ok)
            ok[idx] = self._min_clearance(cx[idx], cy[idx], jac[idx], p[None]) > CLEARANCE_NM - slack
        for samples in self.route_sample_sets:
            idx = np.flatnonzero(ok)
            ok[idx] = self._min_clearance(cx[idx], cy[idx], jac[idx], samples) > CLEARANCE_NM - slack
        return ok

    def approx_score(self, cx, cy, jac) -> np.ndarray:
        scores = np.empty(cx.size)
        for i in range(cx.size):
            d = self.coast_mid - (cx[i], cy[i])
            near = np.flatnonzero(np.hypot(d[:, 0], d[:, 1]) < self.zone_radius * 1.01 + 0.05)
            if near.size == 0:
                scores[i] = 0.0
                continue
            u = np.linalg.solve(jac[i], d[near].T).T  # back into the origin plane
            inside = shapely.contains_xy(self.score_zone, u[:, 0], u[:, 1])
            scores[i] = float(self.coast_len[near][inside].sum())
        return scores

    # -- exact check ----------------------------------------------------------------------------------
    def exact(self, lat: float, lon: float) -> dict:
        t = aeqd(lat, lon)
        water = to_plane(self.water, t)
        chart = to_plane(self.chart_box, t)
        bnd = water.boundary
        shapely.prepare(water)
        res = {"lat": lat, "lon": lon, "points": {}, "routes": {}}
        ok = True
        parts = set()
        for ship, (start, goal) in self.ships.items():
            for tag, p in (("start", start), ("goal", goal)):
                pt = Point(p)
                inside = water.contains(pt)
                clear = bnd.distance(pt) if inside else -bnd.distance(pt)
                parts.add(next((k for k, poly in enumerate(polygons(water)) if poly.contains(pt)), None))
                res["points"][f"{ship} {tag}"] = clear
                ok &= inside and clear > CLEARANCE_NM
            line = LineString([start, goal])
            inside = water.contains(line)
            # Outside water: minus the length of the route that is on land.
            clear = bnd.distance(line) if inside else -float(line.difference(water).length)
            res["routes"][ship] = (inside, clear)
            ok &= inside and clear > CLEARANCE_NM
        res["one_water_body"] = len(parts) == 1 and None not in parts
        res["feasible"] = bool(ok and res["one_water_body"])
        res["score"] = float(shoreline(water, chart).intersection(self.score_zone).length)
        res["box_edge_distance"] = float(min(chart.exterior.distance(Point(p)) for p in self.endpoints))
        res["route_mean_clearance"] = float(np.mean([bnd.distance(Point(p)) for p in self.route_samples]))
        return res


def grid(x0: float, y0: float, x1: float, y1: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    xs = np.arange(math.floor(x0 / step), math.ceil(x1 / step) + 1) * step
    ys = np.arange(math.floor(y0 / step), math.ceil(y1 / step) + 1) * step
    gx, gy = np.meshgrid(xs, ys)
    return gx.ravel(), gy.ravel()


def search(region: Region) -> tuple[dict, dict]:
    stats = {}
    ras = region.raster
    ny, nx = ras.s.shape
    iy, ix = np.meshgrid(np.arange(0, ny, COARSE_STRIDE), np.arange(0, nx, COARSE_STRIDE), indexing="ij")
    iy, ix = iy.ravel(), ix.ravel()
    cx, cy, _lat, _lon, jac, keep = region.candidates(ras.x0 + ras.h * ix, ras.y0 + ras.h * iy, with_mask=True)
    iy, ix = iy[keep], ix[keep]
    stats["coarse candidates"] = cx.size
    ok = region.feasible(cx, cy, jac, COARSE_SLACK_NM)
    stats["coarse feasible"] = int(ok.sum())
    if not ok.any():
        raise RuntimeError(f"{region.name}: no feasible origin on the coarse grid")
    cx, cy, jac = cx[ok], cy[ok], jac[ok]
    score = region.coarse_score()[iy[ok], ix[ok]]
    order = np.lexsort((cy, cx, -score))
    seeds: list[int] = []
    for i in order:  # best seeds, at least one window apart
        if all(math.hypot(cx[i] - cx[j], cy[i] - cy[j]) > 2 * FINE_HALF_WIDTH_NM for j in seeds):
            seeds.append(int(i))
        if len(seeds) == N_SEEDS:
            break
    fx, fy = [], []
    for i in seeds:
        gx, gy = grid(
            cx[i] - FINE_HALF_WIDTH_NM,
            cy[i] - FINE_HALF_WIDTH_NM,
            cx[i] + FINE_HALF_WIDTH_NM,
            cy[i] + FINE_HALF_WIDTH_NM,
            FINE_NM,
        )
        fx.append(gx)
        fy.append(gy)
    pts = (
        np.unique(
            np.round(np.column_stack([np.concatenate(fx), np.concatenate(fy)]) / FINE_NM).astype(np.int64),
            axis=0,
        )
        * FINE_NM
    )
    fx, fy, flat, flon, fjac = region.candidates(pts[:, 0], pts[:, 1])
    stats["fine candidates"] = fx.size
    ok = region.feasible(fx, fy, fjac, -SEARCH_MARGIN_NM)
    stats["fine feasible"] = int(ok.sum())
    fx, fy, flat, flon, fjac = fx[ok], fy[ok], flat[ok], flon[ok], fjac[ok]
    fscore = region.approx_score(fx, fy, fjac)
    order = np.lexsort((fy, fx, -fscore))[:N_EXACT]
    best = None
    seen = set()
    n_exact = 0
    for i in order:
        key = (round(float(flat[i]), DECIMALS), round(float(flon[i]), DECIMALS))
        if key in seen:
            continue
        seen.add(key)
        res = region.exact(*key)
        n_exact += 1
        if res["feasible"] and (best is None or res["score"] > best["score"]):
            best = res
    stats["exact checks"] = n_exact
    if best is None:
        raise RuntimeError(f"{region.name}: no candidate passed the exact check")
    return best, stats


def report(region: Region, best: dict, stats: dict, seconds: float) -> None:
    print(f"== {region.name}: origin lat {best['lat']:.{DECIMALS}f}, lon {best['lon']:.{DECIMALS}f}")
    print("   search: " + ", ".join(f"{k} {v}" for k, v in stats.items()) + f"; {seconds:.1f} s")
    print(f"   feasible (exact, own aeqd plane): {best['feasible']}; all in one water body: {best['one_water_body']}")
    print(f"   score: shoreline within {SCORE_RADIUS_NM:g} nm of the routes = {best['score']:.3f} nm")
    print(
        f"   mean route clearance {best['route_mean_clearance']:.3f} nm; nearest start/goal to the box "
        f"edge {best['box_edge_distance']:.3f} nm"
    )
    for ship in region.ships:
        s, g = best["points"][f"{ship} start"], best["points"][f"{ship} goal"]
        inside, r = best["routes"][ship]
        print(
            f"   {ship}: start clearance {s:.3f} nm, goal clearance {g:.3f} nm, "
            f"route in water {inside}, route min clearance {r:.3f} nm"
        )
    print(f"   (constraints: start/goal and routes > {CLEARANCE_NM} nm from land)")


def main() -> int:
    total = time.perf_counter()
    for name in SCENARIOS:
        t0 = time.perf_counter()
        region = Region(name)
        best, stats = search(region)
        report(region, best, stats, time.perf_counter() - t0)
    print(f"total {time.perf_counter() - total:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
