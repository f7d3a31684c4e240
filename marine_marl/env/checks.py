"""Checks of what callers hand the environments: seeds and the batched core's step inputs. A bad one is an InputError
saying what was expected, before anything is computed."""

from __future__ import annotations

import numpy as np

from marine_marl.errors import InputError


def check_seed(seed, key: str = "seed") -> int:
    """``seed`` as an int; InputError at ``key`` unless it is a non-negative integer (Python's or numpy's, not bool:
    a float would be truncated silently, a negative one is refused by numpy's SeedSequence)."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise InputError(f"a seed must be a non-negative integer, got {seed!r} ({type(seed).__name__})", key=key)
    if seed < 0:
        raise InputError(f"a seed must be a non-negative integer, got {seed}", key=key)
    return int(seed)


def step_inputs(actions, driven, shape: tuple[int, int]) -> tuple[np.ndarray | None, np.ndarray]:
    """(actions, driven) of ``World.step`` for B x N ships (``shape``), as arrays: ``driven`` a (B, N) mask (none
    when None), ``actions`` (B, N, 2) numbers, never broadcast from another shape."""
    if driven is not None:
        driven = np.asarray(driven)
        if driven.shape != shape or driven.dtype.kind not in "biuf":
            raise InputError(f"driven must be a (B, N) = {shape} mask, got {driven.dtype} of shape {driven.shape}")
        if actions is None and driven.any():
            raise InputError("World.step(): driven ships need actions")
    if actions is not None:
        actions = np.asarray(actions)
        if actions.shape != (*shape, 2) or actions.dtype.kind not in "biuf":
            raise InputError(
                f"actions must be (B, N, 2) = {(*shape, 2)} numbers, got {actions.dtype} of shape {actions.shape}"
            )
    return actions, np.zeros(shape, bool) if driven is None else np.asarray(driven, bool)
