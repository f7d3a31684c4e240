"""What every part of the generator shares: the purposes and their seed streams, the configs' base, the error."""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict

from marine_marl.errors import MarineMarlError

Purpose = Literal["train", "eval", "benchmark"]
PURPOSES = {"train": 1, "eval": 2, "benchmark": 3}  # first word of the seed sequence: the seed spaces never meet


class GenerationError(MarineMarlError):
    """The configuration left no way to place the waters or the ships within the allowed tries."""


def _ordered(r):
    if r[0] > r[1]:
        raise ValueError(f"give (low, high) with low <= high, got {r}")
    return r


Range = Annotated[tuple[float, float], AfterValidator(_ordered)]
IntRange = Annotated[tuple[int, int], AfterValidator(_ordered)]


class FrozenConfig(BaseModel):
    # frozen: configs are hashable, so charts and samplers can be cached per config
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def seed_streams(seed: int, purpose: str) -> tuple[np.random.Generator, np.random.Generator]:
    """Independent streams for the waters and the ships of one (purpose, seed)."""
    if purpose not in PURPOSES:
        raise ValueError(f"purpose must be one of {', '.join(PURPOSES)}, got {purpose!r}")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    waters, ships = np.random.SeedSequence([PURPOSES[purpose], int(seed)]).spawn(2)
    return np.random.default_rng(waters), np.random.default_rng(ships)


def uniform(rng, r) -> float:
    return float(rng.uniform(r[0], r[1]))
