"""Keyframed particles: states at times t_k, matched by particle id, interpolated between keys.

Each key holds, per particle id, a position, a momentum, a matrix momentum mu and a sigma.
Between keys the states are interpolated component by component, linearly or by a cubic Bezier
segment (thesis 7.4) whose inner control points follow the neighbouring keys (Catmull-Rom
tangents, so the motion is C1 through every key and passes through each key exactly). Ids must be
the same in every key: a particle that appears or vanishes mid-shot is refused, naming it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from jetsolve.field.jet_field import JetField

__all__ = ["INTERPOLATIONS", "Keyframe", "KeyframedField", "Timeline"]

INTERPOLATIONS = ("linear", "bezier")


@dataclass(frozen=True)
class Keyframe:
    """The particles at one time: id -> (position, momentum, mu or None, sigma)."""

    time: float
    ids: tuple[str, ...]
    positions: np.ndarray  # (n, d)
    momenta: np.ndarray  # (n, d)
    mu: np.ndarray  # (n, d, d), zeros for 0-jets
    sigma: np.ndarray  # (n,)

    @classmethod
    def from_particles(cls, time: float, particles: Mapping[str, Mapping]) -> Keyframe:
        """From ``{id: {"position", "momentum", "mu" (optional), "sigma"}}``."""
        ids = tuple(sorted(particles))
        if not ids:
            raise ValueError(f"the key at t = {time:g} has no particles")
        d = len(particles[ids[0]]["position"])

        def take(name, default):
            return np.array([particles[i].get(name, default) for i in ids], dtype=float)

        mu = np.array(
            [
                particles[i].get("mu") if particles[i].get("mu") is not None else np.zeros((d, d))
                for i in ids
            ],
            dtype=float,
        )
        return cls(
            float(time),
            ids,
            take("position", None),
            take("momentum", None),
            mu,
            take("sigma", None),
        )


def _bezier(p0, p1, p2, p3, s):
    """Cubic Bezier with control points p0..p3 at parameter s in [0, 1]."""
    u = 1.0 - s
    return u**3 * p0 + 3 * u * u * s * p1 + 3 * u * s * s * p2 + s**3 * p3


class Timeline:
    """Keys sorted by time, with their states interpolated at any time in their span."""

    def __init__(
        self, keys: Sequence[Keyframe], interpolation: str = "bezier", *, loop: bool = False
    ):
        if interpolation not in INTERPOLATIONS:
            raise ValueError(
                f"interpolation must be one of {INTERPOLATIONS}, got {interpolation!r}"
            )
        if not keys:
            raise ValueError("a timeline needs at least one key")
        keys = sorted(keys, key=lambda k: k.time)
        times = np.array([k.time for k in keys])
        if np.any(np.diff(times) <= 0):
            raise ValueError(f"two keys share a time: {times.tolist()}")
        first = keys[0]
        for key in keys[1:]:
            if key.ids != first.ids:
                missing = sorted(set(first.ids) ^ set(key.ids))
                raise ValueError(
                    f"the key at t = {key.time:g} does not have the same particles as the key at "
                    f"t = {first.time:g} (differing ids: {', '.join(missing[:5])})"
                )
        self.keys, self.times, self.interpolation = keys, times, interpolation
        #: Times past the last key wrap around to the first (playback starts again).
        self.loop = bool(loop)
        self._stack = {
            name: np.stack([getattr(k, name) for k in keys])
            for name in ("positions", "momenta", "mu", "sigma")
        }

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    def wrapped(self, t: float) -> float:
        """``t`` brought back into [start, end] when the timeline loops (past the end it starts
        again at the first key; the last key itself is reached at ``end``); else ``t`` itself."""
        span = self.end - self.start
        if not self.loop or span <= 0 or self.start <= t <= self.end:
            return float(t)
        return float(self.start + (t - self.start) % span)

    def _value(self, name: str, t: float) -> np.ndarray:
        values = self._stack[name]
        t = self.wrapped(t)
        if len(self.times) == 1 or t <= self.times[0]:
            return values[0]
        if t >= self.times[-1]:
            return values[-1]
        k = int(np.searchsorted(self.times, t, side="right") - 1)
        t0, t1 = self.times[k], self.times[k + 1]
        s = (t - t0) / (t1 - t0)
        a, b = values[k], values[k + 1]
        if self.interpolation == "linear":
            return (1 - s) * a + s * b
        # Catmull-Rom tangents (one-sided at the ends), as Bezier control points
        before = values[k - 1] if k > 0 else a
        after = values[k + 2] if k + 2 < len(values) else b
        tb = self.times[k - 1] if k > 0 else t0
        ta = self.times[k + 2] if k + 2 < len(values) else t1
        slope_a = (b - before) / (t1 - tb)
        slope_b = (after - a) / (ta - t0)
        h = (t1 - t0) / 3.0
        return _bezier(a, a + h * slope_a, b - h * slope_b, b, s)

    def state_at(self, t: float) -> dict[str, np.ndarray]:
        """Interpolated ``positions``, ``momenta``, ``mu``, ``sigma``, in ``keys[0].ids`` order."""
        return {name: self._value(name, t) for name in self._stack}

    def field_at(self, t: float, *, a: float = 1.0, tol: float = 1e-9) -> JetField:
        """The particles' field at time ``t`` (held at the first / last key outside the span,
        or wrapped into it when the timeline loops)."""
        sigma = self._value("sigma", t)
        if np.any(sigma <= 0):
            raise ValueError(f"the interpolated sigma at t = {t:g} is not positive")
        return JetField(
            self._value("positions", t),
            self._value("momenta", t),
            self._value("mu", t),
            sigma=sigma,
            a=a,
            tol=tol,
        )


class KeyframedField:
    """u(x, t) of a :class:`Timeline` (the ``TimeField`` protocol of ``jetsolve.deform``)."""

    def __init__(self, timeline: Timeline, *, a: float = 1.0, tol: float = 1e-9):
        self.timeline, self.a, self.tol = timeline, a, tol
        self._cache: tuple[float, JetField] | None = None

    @property
    def dim(self) -> int:
        return self.timeline.keys[0].positions.shape[1]

    def velocity_and_gradient(self, points, t: float):
        if self._cache is None or self._cache[0] != t:  # RK4 stages reuse one time twice
            self._cache = (t, self.timeline.field_at(t, a=self.a, tol=self.tol))
        u, grad = self._cache[1].velocity_and_gradient(points)
        return u, grad
