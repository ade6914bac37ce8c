"""Scalar profiles along a curve (sigma, speed) as functions of arc-length fraction.

A profile is given in one of three forms (the scene format's spelling):

- a number ``c``: constant;
- ``{"start": a, "end": b}``: linear in the arc-length fraction f, ``a + (b - a) f``;
- ``{"values": [v_0, ..., v_{m-1}]}``: piecewise linear through ``v_k`` at the evenly
  spaced fractions ``f_k = k / (m - 1)`` (a single value is a constant).

All three are stored the same way, as values at increasing knots from 0 to 1, and
evaluated with linear interpolation, so the end values are reproduced exactly.
"""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

__all__ = ["Profile", "parse_profile"]

# Fractions this far outside [0, 1] are rounding and are clipped; farther is an error.
_FRACTION_SLACK = 1e-9


def _is_number(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


@dataclass(frozen=True, eq=False)
class Profile:
    """A piecewise-linear scalar function of the arc-length fraction f in [0, 1].

    Parameters
    ----------
    knots : array_like, shape (m,)
        Strictly increasing fractions, ``knots[0] == 0`` and ``knots[-1] == 1``, m >= 2.
    values : array_like, shape (m,)
        Finite values at the knots.
    """

    knots: np.ndarray
    values: np.ndarray

    def __post_init__(self):
        knots = np.array(self.knots, dtype=float)
        values = np.array(self.values, dtype=float)
        if knots.ndim != 1 or knots.size < 2:
            raise ValueError(
                f"knots must be a 1-D array of at least 2 fractions, got shape {knots.shape}"
            )
        if values.shape != knots.shape:
            raise ValueError(
                f"values must have the shape of knots {knots.shape}, got {values.shape}"
            )
        if knots[0] != 0.0 or knots[-1] != 1.0 or np.any(np.diff(knots) <= 0):
            raise ValueError(f"knots must increase strictly from 0 to 1, got {knots.tolist()}")
        if not np.all(np.isfinite(values)):
            raise ValueError(f"values must be finite, got {values.tolist()}")
        knots.setflags(write=False)
        values.setflags(write=False)
        object.__setattr__(self, "knots", knots)
        object.__setattr__(self, "values", values)

    @classmethod
    def constant(cls, value: float) -> Profile:
        """The profile equal to ``value`` everywhere."""
        return cls(np.array([0.0, 1.0]), np.array([value, value], dtype=float))

    def __call__(self, fractions) -> np.ndarray:
        """Evaluate at arc-length fractions.

        Parameters
        ----------
        fractions : array_like, shape (n,)
            Values in [0, 1].

        Returns
        -------
        ndarray, shape (n,)
        """
        f = np.asarray(fractions, dtype=float)
        if not np.all(np.isfinite(f)):
            raise ValueError("fractions must be finite")
        if np.any(f < -_FRACTION_SLACK) or np.any(f > 1.0 + _FRACTION_SLACK):
            raise ValueError(f"fractions must lie in [0, 1], got min {f.min()} max {f.max()}")
        return np.interp(np.clip(f, 0.0, 1.0), self.knots, self.values)

    @property
    def minimum(self) -> float:
        """Smallest value (attained at a knot, since the profile is piecewise linear)."""
        return float(self.values.min())

    @property
    def maximum(self) -> float:
        """Largest value (attained at a knot)."""
        return float(self.values.max())

    @property
    def mean(self) -> float:
        """Mean over f in [0, 1]: the trapezoid integral, exact for a piecewise-linear profile."""
        return float(np.sum(0.5 * (self.values[1:] + self.values[:-1]) * np.diff(self.knots)))


def parse_profile(spec, name: str = "profile") -> Profile:
    """Build a :class:`Profile` from its scene-format spelling.

    Parameters
    ----------
    spec : float or dict
        A number, ``{"start": a, "end": b}`` or ``{"values": [...]}`` (module docstring).
    name : str
        The key the profile came from, used in error messages (e.g. ``"sigma"``).

    Returns
    -------
    Profile

    Raises
    ------
    ValueError
        If ``spec`` has none of the three forms or holds non-finite numbers.
    """
    if _is_number(spec):
        if not np.isfinite(spec):
            raise ValueError(f"{name} must be finite, got {spec!r}")
        return Profile.constant(float(spec))
    if isinstance(spec, Mapping):
        keys = set(spec)
        if keys == {"start", "end"}:
            start, end = spec["start"], spec["end"]
            for key, value in (("start", start), ("end", end)):
                if not _is_number(value) or not np.isfinite(value):
                    raise ValueError(f"{name}.{key} must be a finite number, got {value!r}")
            return Profile(np.array([0.0, 1.0]), np.array([start, end], dtype=float))
        if keys == {"values"}:
            values = spec["values"]
            if (
                isinstance(values, (str, bytes, Mapping))
                or not hasattr(values, "__len__")
                or len(values) == 0
                or not all(_is_number(v) and np.isfinite(v) for v in values)
            ):
                raise ValueError(
                    f"{name}.values must be a non-empty list of finite numbers, got {values!r}"
                )
            if len(values) == 1:
                return Profile.constant(float(values[0]))
            return Profile(np.linspace(0.0, 1.0, len(values)), np.asarray(values, dtype=float))
    raise ValueError(
        f"{name} must be a number, {{'start': a, 'end': b}} or {{'values': [...]}}, got {spec!r}"
    )
