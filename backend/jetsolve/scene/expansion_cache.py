"""Element expansions kept for elements seen again unchanged.

A live session solves a scene on every edit, and most edits (every step of a particle drag)
leave the generators as they were. Expanding one is not cheap: for the tornado preset's helix of
8 1-jets (arc-length sampling and Frenet frames) it is more than half of the solve of a drag
step (``bench/bench_revision.py`` measures it). The cache is keyed
by the element's canonical JSON text and the dimension, so a hit is the expansion of an equal
element; expansion is deterministic (Poisson fills are seeded). The particle limit is checked on
every hit (the limit only ever refuses an element, it never cuts one short).

Cached expansions are shared: their arrays are made read-only, so a caller that writes into one
fails instead of changing what the next scene gets. The cache holds at most ``CACHE_PARTICLES``
particles in all, the least recently used element going first: at 200 bytes a particle
(positions, sigma, target velocity, gradient and frame) that is about 15 MiB, plus the keys (each
element's JSON text), and a scene of many small elements fits whole.
"""

from __future__ import annotations

import json
import threading
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import fields

import numpy as np

from jetsolve.scene.generators import GeneratedParticles, expand_element

__all__ = ["CACHE_PARTICLES", "MAX_CACHED_PARTICLES", "expand_element_cached", "clear"]

#: Particles kept in all (least recently used elements first out).
CACHE_PARTICLES = 80_000
#: Larger expansions are not kept: they would push out everything else, and their solve dwarfs
#: their expansion.
MAX_CACHED_PARTICLES = CACHE_PARTICLES // 4

_cache: OrderedDict[tuple[str, int], GeneratedParticles] = OrderedDict()
_cached_particles = 0
_lock = threading.Lock()


def _key(element: Mapping, dim: int) -> tuple[str, int] | None:
    try:
        return json.dumps(element, sort_keys=True, allow_nan=False), dim
    except (TypeError, ValueError):  # not plain JSON (a caller's own types): not cached
        return None


def _read_only(gen: GeneratedParticles) -> GeneratedParticles:
    for f in fields(gen):
        value = getattr(gen, f.name)
        if isinstance(value, np.ndarray):
            value.setflags(write=False)
    return gen


def expand_element_cached(element: Mapping, dim: int, max_particles: int) -> GeneratedParticles:
    """:func:`jetsolve.scene.generators.expand_element`, remembered for an equal element.

    The arrays of a remembered expansion are read-only (every caller shares them).
    """
    global _cached_particles
    key = _key(element, dim)
    hit = None
    if key is not None:
        with _lock:
            hit = _cache.get(key)
            if hit is not None:
                _cache.move_to_end(key)
        # over a lower limit than when it was kept: expanding again raises the limit's error
        if hit is not None and len(hit.positions) <= max_particles:
            return hit
    gen = expand_element(element, dim, max_particles=max_particles)  # a ValueError is never cached
    if key is None or len(gen.positions) > MAX_CACHED_PARTICLES:
        return gen
    gen = _read_only(gen)
    with _lock:
        old = _cache.pop(key, None)
        _cached_particles -= len(old.positions) if old is not None else 0
        _cache[key] = gen
        _cached_particles += len(gen.positions)
        while _cached_particles > CACHE_PARTICLES:
            _, out = _cache.popitem(last=False)
            _cached_particles -= len(out.positions)
    return gen


def clear() -> None:
    """Forget every kept expansion."""
    global _cached_particles
    with _lock:
        _cache.clear()
        _cached_particles = 0
