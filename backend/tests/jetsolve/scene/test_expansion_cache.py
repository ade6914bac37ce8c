"""Element expansions remembered between solves: the same particles as a fresh expansion,
shared read-only."""

import copy

import numpy as np
import pytest

from jetsolve.scene import expansion_cache as expansion_cache
from jetsolve.scene.expansion_cache import expand_element_cached
from jetsolve.scene.generators import expand_element
from jetsolve.scene.pipeline import solve_scene

HELIX = {
    "id": "core",
    "type": "helix",
    "order": 1,
    "center": [0, 0, 0],
    "axis": [0, 1, 0],
    "radius": 0.5,
    "pitch": 1.5,
    "turns": 2,
    "sampling": {"count": 8},
    "sigma": {"start": 0.4, "end": 1.1},
    "speed": 1.0,
    "frame": "frenet",
    "gradient": {"mode": "relative", "terms": [{"name": "Rz", "weight": 2.0}]},
}


@pytest.fixture(autouse=True)
def _empty_cache():
    expansion_cache.clear()
    yield
    expansion_cache.clear()


def test_an_equal_element_gets_the_kept_expansion_which_equals_a_fresh_one():
    first = expand_element_cached(HELIX, 3, 1000)
    # equal, not the same object, keys in another order
    again = expand_element_cached(dict(reversed(list(copy.deepcopy(HELIX).items()))), 3, 1000)
    assert again is first
    fresh = expand_element(HELIX, 3, max_particles=1000)
    for name in ("positions", "sigma", "target_velocity", "target_gradient"):
        np.testing.assert_array_equal(getattr(first, name), getattr(fresh, name))
    with pytest.raises(ValueError, match="read-only"):
        first.positions[0, 0] = 9.0


def test_a_changed_element_is_expanded_anew_and_the_limit_is_checked_on_every_hit():
    first = expand_element_cached(HELIX, 3, 1000)
    assert expand_element_cached(dict(HELIX, radius=0.7), 3, 1000) is not first
    assert expand_element_cached(HELIX, 3, 8) is first  # another limit it fits under: the same
    with pytest.raises(ValueError, match="limit"):
        expand_element_cached(HELIX, 3, 7)
    wider = expand_element_cached(dict(HELIX, radius=0.7), 3, 1000)
    radial = np.linalg.norm(wider.positions[:, [0, 2]], axis=1)
    np.testing.assert_allclose(radial, 0.7, rtol=1e-12)


def test_a_refused_element_is_refused_every_time():
    bad = dict(HELIX, radius=-1.0)
    for _ in range(2):
        with pytest.raises(ValueError, match="radius"):
            expand_element_cached(bad, 3, 1000)


def test_large_expansions_are_not_kept_and_the_cache_stays_bounded(monkeypatch):
    monkeypatch.setattr(expansion_cache, "MAX_CACHED_PARTICLES", 4)
    assert expand_element_cached(HELIX, 3, 1000) is not expand_element_cached(HELIX, 3, 1000)
    monkeypatch.setattr(expansion_cache, "MAX_CACHED_PARTICLES", 1000)
    monkeypatch.setattr(expansion_cache, "CACHE_PARTICLES", 16)  # two helices of 8
    kept = [expand_element_cached(dict(HELIX, radius=0.5 + 0.1 * k), 3, 1000) for k in range(3)]
    assert expand_element_cached(dict(HELIX, radius=0.7), 3, 1000) is kept[2]
    assert expand_element_cached(dict(HELIX, radius=0.6), 3, 1000) is kept[1]
    assert (
        expand_element_cached(dict(HELIX, radius=0.5), 3, 1000) is not kept[0]
    )  # the oldest went out


def test_a_scene_solved_with_kept_expansions_equals_one_solved_from_scratch():
    doc = {
        "schemaVersion": 1,
        "dim": 3,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-3, -1, -3], "max": [3, 5, 3]},
        "particles": [
            {
                "id": "p",
                "position": [0.0, 2.0, 0.0],
                "sigma": 0.5,
                "order": 0,
                "targetVelocity": [0.5, 0, 0],
            }
        ],
        "elements": [HELIX],
    }
    solve_scene(doc)  # keeps the helix
    moved = copy.deepcopy(doc)
    moved["particles"][0]["position"] = [0.4, 2.0, 0.1]
    kept = solve_scene(moved)
    expansion_cache.clear()
    scratch = solve_scene(moved)
    np.testing.assert_array_equal(kept.field.positions, scratch.field.positions)
    np.testing.assert_allclose(kept.field.momenta, scratch.field.momenta, rtol=0, atol=1e-14)
    np.testing.assert_allclose(kept.field.mu, scratch.field.mu, rtol=0, atol=1e-14)
