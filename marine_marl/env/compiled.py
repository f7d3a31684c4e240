"""The env's compiled passes call kernels of other modules (``sense``, ``events``). numba's cache checks only the file
of the function it compiles, and a pass compiles the kernels it calls into itself: each pass carries, in its closure,
a hash of those modules' sources (``sources_hash``), which the cache index does hash, so that an edit to any of them
recompiles it."""

from __future__ import annotations

import hashlib
from pathlib import Path
from types import ModuleType


def sources_hash(modules: tuple[ModuleType, ...]) -> str:
    h = hashlib.sha256()
    for module in modules:
        h.update(Path(module.__file__).read_bytes())
    return h.hexdigest()
