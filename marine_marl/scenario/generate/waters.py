"""Generated restricted waters (§4.2, Fig. 7): shores, islands and channel walls in a square box, opened so that no
passage is narrower than a ship could use. Built once per (purpose, seed) with shapely; the simulator only sees the
chart's segments."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import shapely
from pydantic import Field
from shapely import affinity
from shapely.geometry import box as shapely_box

from marine_marl.geo.chart import Chart
from marine_marl.geo.projection import LocalProjection
from marine_marl.scenario.generate.base import (
    FrozenConfig,
    GenerationError,
    IntRange,
    Purpose,
    Range,
    seed_streams,
    uniform,
)


class WatersConfig(FrozenConfig):
    """Generated restricted waters. Lengths in nm; ``(low, high)`` pairs are uniform ranges."""

    side_nm: float = Field(8.0, gt=1.0, le=50.0, description="Side of the square chart box, centred on the origin.")
    origin: tuple[float, float] = Field(
        (0.0, 0.0),
        description="(lat, lon) of the local plane, for GeoJSON output; "
        "open sea far from any coast, so never a real chart.",
    )
    shores_p: tuple[float, float, float] = Field((0.2, 0.45, 0.35), description="Probability of 0, 1, 2 shores.")
    shore_depth_nm: Range = Field((0.4, 1.6), description="How far a shore reaches in from its box edge.")
    shore_meander_nm: float = Field(0.35, ge=0.0, description="Amplitude of a coastline's meanders.")
    meander_wavelength_nm: Range = Field((0.8, 4.0), description="Wavelengths of the meanders.")
    channel_p: float = Field(0.5, ge=0.0, le=1.0, description="Probability of a pair of channel walls.")
    channel_width_nm: Range = Field((0.6, 1.5), description="Width of the passage between the walls.")
    channel_length_nm: Range = Field((1.5, 3.5), description="Length of the walls along the passage.")
    channel_wall_nm: Range = Field((0.3, 1.0), description="Thickness of a free-standing wall.")
    channel_closed_p: float = Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="Probability that the walls run out past the box, so the passage is the only way through.",
    )
    channel_meander_nm: float = Field(0.06, ge=0.0, description="Meander of the walls' faces (roughly parallel).")
    n_islands: IntRange = Field((2, 7), description="Number of islands.")
    island_radius_nm: Range = Field((0.15, 0.7), description="Mean radius of an island.")
    island_roughness: float = Field(
        0.3, ge=0.0, lt=1.0, description="Radial harmonics' amplitude, fraction of the radius (0 gives discs)."
    )
    min_passage_nm: float = Field(
        0.5,
        gt=0.0,
        description="Narrower water is closed off (morphological opening): no passage a ship could not use.",
    )
    land_fraction: Range = Field(
        (0.12, 0.6),
        description="Accepted share of the box that is land (restricted but navigable); other draws are retried.",
    )
    vertex_spacing_nm: float = Field(0.05, gt=0.0, description="Spacing of drawn coastline vertices.")
    simplify_nm: float = Field(0.005, ge=0.0, description="Simplification tolerance of the final water polygon.")
    max_tries: int = Field(100, ge=1, description="Draws before giving up.")


def _meander(rng, u: np.ndarray, amp: float, wavelengths) -> np.ndarray:
    """A smooth random offset along u: three sinusoids whose amplitudes sum to ``amp``."""
    w = rng.dirichlet(np.ones(3)) * amp
    lam = rng.uniform(*wavelengths, size=3)
    phase = rng.uniform(0.0, 2.0 * np.pi, size=3)
    return (w[:, None] * np.sin(2.0 * np.pi * u[None, :] / lam[:, None] + phase[:, None])).sum(axis=0)


def _shore(rng, side: int, cfg: WatersConfig):
    """Land along one box edge (0 south, 1 east, 2 north, 3 west) up to a meandering coastline."""
    h, far = cfg.side_nm / 2.0, cfg.side_nm  # `far`: land runs out past the box, which clips it
    depth = uniform(rng, cfg.shore_depth_nm)
    x = np.arange(-far, far + cfg.vertex_spacing_nm, cfg.vertex_spacing_nm)
    y = -h + depth + _meander(rng, x, min(cfg.shore_meander_nm, 0.8 * depth), cfg.meander_wavelength_nm)
    land = shapely.Polygon(np.vstack([np.column_stack([x, y]), [[far, -far], [-far, -far]]]))
    return affinity.rotate(land, 90.0 * side, origin=(0.0, 0.0))


def _channel(rng, cfg: WatersConfig, closed: bool) -> list:
    """Two roughly parallel walls around a passage, at a random place and direction near the box's middle."""
    h = cfg.side_nm / 2.0
    width, length = uniform(rng, cfg.channel_width_nm), uniform(rng, cfg.channel_length_nm)
    u = np.arange(-length / 2.0, length / 2.0 + 1e-9, cfg.vertex_spacing_nm)
    walls = []
    for sign in (1.0, -1.0):
        face = width / 2.0 + _meander(rng, u, cfg.channel_meander_nm, cfg.meander_wavelength_nm)
        back = np.full_like(u, 2.0 * cfg.side_nm) if closed else face + uniform(rng, cfg.channel_wall_nm)
        ring = np.vstack([np.column_stack([u, sign * face]), np.column_stack([u, sign * back])[::-1]])
        walls.append(shapely.Polygon(ring))
    angle = float(rng.uniform(0.0, 180.0))
    cx, cy = rng.uniform(-h / 2.0, h / 2.0, size=2)
    return [affinity.translate(affinity.rotate(w, angle, origin=(0.0, 0.0)), cx, cy) for w in walls]


def _island(rng, cfg: WatersConfig):
    """A star-shaped island: a circle whose radius varies with bearing by three random harmonics."""
    h = cfg.side_nm / 2.0
    radius = uniform(rng, cfg.island_radius_nm)
    n = max(16, int(2.0 * np.pi * radius / cfg.vertex_spacing_nm))
    theta = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    k = np.arange(1, 4)
    amp = rng.uniform(0.0, cfg.island_roughness, size=3) / k
    phase = rng.uniform(0.0, 2.0 * np.pi, size=3)
    r = radius * (1.0 + (amp[:, None] * np.cos(k[:, None] * theta + phase[:, None])).sum(axis=0))
    r = np.maximum(r, 0.4 * radius)  # stays star-shaped about its centre, hence a simple polygon
    cx, cy = rng.uniform(-h, h, size=2)
    return shapely.Polygon(np.column_stack([cx + r * np.sin(theta), cy + r * np.cos(theta)]))


def _largest(geom):
    parts = [p for p in shapely.get_parts(geom) if isinstance(p, shapely.Polygon) and not p.is_empty]
    return max(parts, key=lambda p: p.area) if parts else shapely.Polygon()


@lru_cache(maxsize=64)
def drawn_waters(seed: int, purpose: str, cfg: WatersConfig) -> tuple[Chart, str]:
    """The chart of (purpose, seed) and what it holds in words ("1 shore, channel walls, 4 islands"); cached."""
    rng, _ = seed_streams(seed, purpose)
    h = cfg.side_nm / 2.0
    box = shapely_box(-h, -h, h, h)
    for _ in range(cfg.max_tries):
        land, kinds = [], []
        n_shores = int(rng.choice(3, p=np.asarray(cfg.shores_p) / sum(cfg.shores_p)))
        for side in rng.choice(4, size=n_shores, replace=False):
            land.append(_shore(rng, int(side), cfg))
        if n_shores:
            kinds.append(f"{n_shores} shore{'s' * (n_shores > 1)}")
        if rng.random() < cfg.channel_p:
            closed = bool(rng.random() < cfg.channel_closed_p)
            land += _channel(rng, cfg, closed)
            kinds.append("closed channel" if closed else "channel walls")
        n_islands = int(rng.integers(cfg.n_islands[0], cfg.n_islands[1] + 1))
        land += [_island(rng, cfg) for _ in range(n_islands)]
        kinds.append(f"{n_islands} islands")

        water = box.difference(shapely.union_all(land))
        r = cfg.min_passage_nm / 2.0
        water = water.buffer(-r).buffer(r).intersection(box)  # opening: close passages narrower than 2r
        water = _largest(shapely.make_valid(_largest(water).simplify(cfg.simplify_nm)))  # one connected body
        lo, hi = cfg.land_fraction
        if not water.is_empty and lo <= 1.0 - water.area / box.area <= hi:
            chart = Chart(
                name=f"generated_{purpose}_{seed}", water=water, box=box, projection=LocalProjection(*cfg.origin)
            )
            return chart, ", ".join(kinds)
    raise GenerationError(
        f"no waters with a land fraction in {cfg.land_fraction} after {cfg.max_tries} draws ({purpose} seed {seed})"
    )


def generate_waters(seed: int, purpose: Purpose = "train", cfg: WatersConfig | None = None) -> Chart:
    """The generated chart of (purpose, seed); the same object for repeated calls (cached), so environments that
    share waters share one segment grid."""
    return drawn_waters(int(seed), purpose, cfg or WatersConfig())[0]
