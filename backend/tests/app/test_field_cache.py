"""The cache of imported fields: bounded by count and bytes, expiring after the last use."""

import numpy as np
import pytest

from app.field_cache import FieldCache, FieldNotFound, FieldTooLarge
from jetsolve import GridField, summarize


def _data(n=4) -> GridField:
    return GridField(np.ones((n, n, 2)), [-1, -1], [1, 1])


def test_the_cache_keeps_at_most_max_entries_and_drops_the_oldest(tmp_path):
    cache = FieldCache(tmp_path / "s", max_entries=2)
    a, b, c = (cache.put(_data(), summarize(_data()), "npz") for _ in range(3))
    with pytest.raises(FieldNotFound):
        cache.get(a.id)
    assert cache.get(b.id).load().velocity.shape == (4, 4, 2) and cache.get(c.id)
    assert not a.path.exists() and len(cache) == 2
    cache.shutdown()
    assert not (tmp_path / "s").exists()


def test_the_cache_keeps_at_most_max_bytes(tmp_path):
    one = _data(8).velocity.nbytes
    cache = FieldCache(tmp_path / "s", max_entries=10, max_bytes=int(2.5 * one))
    ids = [cache.put(_data(8), summarize(_data(8)), "npz").id for _ in range(3)]
    assert len(cache) == 2 and ids[0] not in [e for e in cache._entries]
    with pytest.raises(FieldTooLarge, match="at most"):
        cache.put(_data(16), summarize(_data(16)), "npz")


def test_fields_expire_after_their_last_use(tmp_path):
    now = [1000.0]
    cache = FieldCache(tmp_path / "s", ttl_seconds=60, clock=lambda: now[0])
    entry = cache.put(_data(), summarize(_data()), "npz")
    now[0] += 50
    cache.get(entry.id)  # a use pushes the expiry back
    now[0] += 50
    assert cache.get(entry.id).id == entry.id
    now[0] += 61
    with pytest.raises(FieldNotFound):
        cache.get(entry.id)
    assert not entry.path.exists()
