"""Element expansions kept for elements seen again unchanged.

A live session solves a scene on every edit, and most edits (every step of a particle drag)
leave the generators as they were. Expanding one is not cheap: the tornado preset's helix of
8 1-jets takes 4.4 ms (arc-length sampling and Frenet frames), against 15 ms for the whole
revision (parse, solve, report, coarse pass; measured in one process on 2026-12-21). The cache
is keyed by the element's canonical JSON text, the dimension and the particle limit, so a hit is
the expansion of an equal element; expansion is deterministic (Poisson fills are seeded).

Cached expansions are shared: their arrays are made read-only, so a caller that writes into one
fails instead of changing what the next scene gets. Only expansions of at most
``MAX_CACHED_PARTICLES`` particles are kept: at 200 bytes a particle (positions, sigma, target
velocity, gradient and frame), the cache holds at most 16 MiB.
"""

from __future__ import annotations

import json
import threading
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import fields

import numpy as np

from .generators import GeneratedParticles, expand_element

#: Elements remembered (least recently used first out): a scene's generators, a few scenes' worth.
CACHE_SIZE = 16
#: Larger expansions are not kept: they are rarer, and the solve dwarfs their expansion.
MAX_CACHED_PARTICLES = 5_000

_cache: OrderedDict[tuple[str, int, int], GeneratedParticles] = OrderedDict()
_lock = threading.Lock()


def _key(element: Mapping, dim: int, max_particles: int) -> tuple[str, int, int] | None:
    try:
        return json.dumps(element, sort_keys=True, allow_nan=False), dim, max_particles
    except (TypeError, ValueError):  # not plain JSON (a caller's own types): not cached
        return None


def _read_only(gen: GeneratedParticles) -> GeneratedParticles:
    for f in fields(gen):
        value = getattr(gen, f.name)
        if isinstance(value, np.ndarray):
            value.setflags(write=False)
    return gen


def expand_element_cached(element: Mapping, dim: int, max_particles: int) -> GeneratedParticles:
    """:func:`jetsolve.generators.expand_element`, remembered for an equal element (read-only arrays)."""
    key = _key(element, dim, max_particles)
    if key is not None:
        with _lock:
            hit = _cache.get(key)
            if hit is not None:
                _cache.move_to_end(key)
                return hit
    gen = expand_element(element, dim, max_particles=max_particles)  # a ValueError is never cached
    if key is None or len(gen.positions) > MAX_CACHED_PARTICLES:
        return gen
    gen = _read_only(gen)
    with _lock:
        _cache[key] = gen
        while len(_cache) > CACHE_SIZE:
            _cache.popitem(last=False)
    return gen


def clear() -> None:
    """Forget every kept expansion."""
    with _lock:
        _cache.clear()
