"""Keyframed particles and the time-dependent field they give."""

import numpy as np
import pytest

from jetsolve.deform.flow import flow_map
from jetsolve.timeline.keyframes import Keyframe, KeyframedField, Timeline


def _key(t, **particles):
    return Keyframe.from_particles(t, particles)


def _moving_keys():
    rng = np.random.default_rng(0)
    keys = []
    for t in (0.0, 0.5, 1.5, 2.0):
        keys.append(
            _key(
                t,
                **{
                    name: {
                        "position": rng.normal(size=2),
                        "momentum": rng.normal(size=2),
                        "mu": rng.normal(size=(2, 2)) * 0.1,
                        "sigma": 0.5 + rng.random(),
                    }
                    for name in ("a", "b", "c")
                },
            )
        )
    return keys


@pytest.mark.parametrize("mode", ["linear", "bezier"])
def test_interpolation_passes_through_every_key(mode):
    keys = _moving_keys()
    line = Timeline(keys, mode)
    for key in keys:
        field = line.field_at(key.time)
        assert np.allclose(field.positions, key.positions, atol=1e-12)
        assert np.allclose(field.momenta, key.momenta, atol=1e-12)
        assert np.allclose(field.sigma, key.sigma, atol=1e-12)


def test_linear_is_the_weighted_mean_and_bezier_is_smooth_through_keys():
    keys = _moving_keys()
    linear = Timeline(keys, "linear")
    mid = linear.field_at(0.25).positions
    assert np.allclose(mid, 0.5 * (keys[0].positions + keys[1].positions))
    bezier = Timeline(keys, "bezier")
    h = 1e-6
    for t in (0.5, 1.5):  # inner keys: the same slope on both sides
        left = (bezier.field_at(t).positions - bezier.field_at(t - h).positions) / h
        right = (bezier.field_at(t + h).positions - bezier.field_at(t).positions) / h
        assert np.allclose(left, right, atol=1e-4)
        left_linear = (linear.field_at(t).positions - linear.field_at(t - h).positions) / h
        right_linear = (linear.field_at(t + h).positions - linear.field_at(t).positions) / h
        assert not np.allclose(left_linear, right_linear, atol=1e-2)  # linear has a corner


def test_bezier_keeps_a_steady_motion_straight():
    keys = [
        _key(t, a={"position": [2 * t, -t], "momentum": [1, 0], "sigma": 1.0})
        for t in (0.0, 1.0, 3.0, 4.0)
    ]
    line = Timeline(keys, "bezier")
    for t in (0.3, 1.7, 3.6):
        assert np.allclose(line.field_at(t).positions, [[2 * t, -t]], atol=1e-12)


def test_keys_must_hold_the_same_particles():
    with pytest.raises(ValueError, match="differing ids: b"):
        Timeline(
            [
                _key(0, a={"position": [0, 0], "momentum": [1, 0], "sigma": 1}),
                _key(
                    1,
                    a={"position": [0, 0], "momentum": [1, 0], "sigma": 1},
                    b={"position": [1, 0], "momentum": [1, 0], "sigma": 1},
                ),
            ]
        )
    with pytest.raises(ValueError, match="share a time"):
        key = _key(0, a={"position": [0, 0], "momentum": [1, 0], "sigma": 1})
        Timeline([key, key])


def test_a_point_follows_a_wind_that_turns_over_the_shot():
    """Wind (1, 0) at t = 0 turning linearly to (0, 1) at t = 1: a point moves by (1/2, 1/2)."""
    wind = {"position": [0.0, 0.0], "sigma": 100.0}
    keys = [
        _key(0.0, w=dict(wind, momentum=[1.0, 0.0])),
        _key(1.0, w=dict(wind, momentum=[0.0, 1.0])),
    ]
    field = KeyframedField(Timeline(keys, "linear"))
    moved = flow_map(field, np.zeros((1, 2)), 1.0, 8).points
    assert np.allclose(moved, [[0.5, 0.5]], atol=1e-4)
