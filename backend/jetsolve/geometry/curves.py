"""Curves in 2D and 3D: the base class, circles and helices (splines are in ``splines``).

Every curve is parametrised by t in [0, 1] (closed curves wrap: t and t + 1 are the same
point) and gives its position r(t), r'(t), r''(t), arc length, and samples evenly spaced
in arc length with their unit tangents and frames (``frames``).

Notes
-----
A curve is made of ``n_pieces`` smooth pieces of equal parameter length (a spline's spans,
a circle's quarters).  Arc length is integrated with 16-point Gauss-Legendre on 8
sub-intervals per piece and
inverted by safeguarded Newton iteration (relative error ~1e-12 for smooth pieces).

Circles and helices run counter-clockwise about their normal / axis n: with e1 the world
axis least aligned with n made perpendicular to n (for n = z, e1 = x) and e2 = n x e1,
``circle(t) = c + r (cos 2 pi t e1 + sin 2 pi t e2)`` and
``helix(t) = c + r (cos theta e1 + sin theta e2) + pitch (theta / 2 pi) n``,
theta = 2 pi turns t.  In 2D the circle uses e1 = x, e2 = y.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np

from jetsolve.geometry.frames import DEFAULT_CURVATURE_TOL, FRAME_MODES, curve_frames
from jetsolve.geometry.layouts import MAX_POINTS

__all__ = [
    "MAX_SAMPLES",
    "CurveSamples",
    "Curve",
    "Circle",
    "Helix",
]

#: Curves refuse to place more samples than this (as layouts do).
MAX_SAMPLES = MAX_POINTS

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(16)
_SUBDIVISIONS = 8
_NEWTON_STEPS = 12


class CurveSamples(NamedTuple):
    """Samples of a curve, evenly spaced in arc length.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Curve parameters.
    arc_length : ndarray, shape (n,)
        Arc length from the start of the curve.
    fraction : ndarray, shape (n,)
        ``arc_length / curve.arc_length`` in [0, 1] (in [0, 1) on closed curves).
    positions : ndarray, shape (n, d)
    tangents : ndarray, shape (n, d)
        Unit tangents.
    frames : ndarray, shape (n, d, d)
        Frames with columns T, N (, B); see ``frames.py``.
    """

    t: np.ndarray
    arc_length: np.ndarray
    fraction: np.ndarray
    positions: np.ndarray
    tangents: np.ndarray
    frames: np.ndarray


class _LengthTable(NamedTuple):
    breaks: np.ndarray  # (K + 1,) parameters
    cumulative: np.ndarray  # (K + 1,) arc length at the breaks


def _vector(name: str, value, dim: int | None = None) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 1 or (dim is not None and arr.size != dim):
        raise ValueError(f"{name} must be a vector of length {dim}, got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return arr


def _positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f"{name} must be a number, got {value!r}")
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return float(value)


def _plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(e1, e2) orthonormal with e1 x e2 = normal (unit)."""
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(normal)))] = 1.0
    e1 = helper - (helper @ normal) * normal
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(normal, e1)


class Curve(abc.ABC):
    """Base class: a regular curve r(t), t in [0, 1] (subclasses are frozen dataclasses)."""

    #: Whether t wraps around (r(0) == r(1)).
    closed: bool

    @property
    @abc.abstractmethod
    def dim(self) -> int:
        """Space dimension d (2 or 3)."""

    @property
    @abc.abstractmethod
    def n_pieces(self) -> int:
        """Number of smooth pieces of [0, 1] (spans; quarter turns for circles/helices)."""

    @abc.abstractmethod
    def _evaluate(self, t: np.ndarray, nu: int) -> np.ndarray:
        """Derivative ``nu`` (0, 1, 2) at parameters t in [0, 1]: shape (n, d)."""

    # --- parameters -------------------------------------------------------------------
    def _parameters(self, t) -> tuple[np.ndarray, bool]:
        arr = np.asarray(t, dtype=float)
        scalar = arr.ndim == 0
        arr = np.atleast_1d(arr)
        if arr.ndim != 1:
            raise ValueError(f"t must be a scalar or 1-D array, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError("t must be finite")
        if self.closed:
            arr = np.where((arr >= 0.0) & (arr <= 1.0), arr, np.mod(arr, 1.0))
        elif np.any(arr < 0.0) or np.any(arr > 1.0):
            raise ValueError(
                f"t must lie in [0, 1] on an open curve, got min {arr.min()} max {arr.max()}"
            )
        return arr, scalar

    def _public(self, t, nu: int) -> np.ndarray:
        arr, scalar = self._parameters(t)
        out = self._evaluate(arr, nu)
        return out[0] if scalar else out

    def position(self, t) -> np.ndarray:
        """r(t): shape (d,) for scalar t, (n, d) for t of shape (n,)."""
        return self._public(t, 0)

    def derivative(self, t) -> np.ndarray:
        """r'(t) = dr/dt, same shapes as :meth:`position`."""
        return self._public(t, 1)

    def second_derivative(self, t) -> np.ndarray:
        """r''(t) = d^2 r/dt^2, same shapes as :meth:`position`."""
        return self._public(t, 2)

    def tangent(self, t) -> np.ndarray:
        """Unit tangent r'/|r'|, same shapes as :meth:`position`.

        Raises
        ------
        ValueError
            Where r'(t) = 0 (a cusp; the tangent is undefined).
        """
        arr, scalar = self._parameters(t)
        d1 = self._evaluate(arr, 1)
        speed = np.linalg.norm(d1, axis=1)
        bad = speed <= 1e-12 * self.arc_length
        if np.any(bad):
            raise ValueError(
                f"curve has a zero derivative at t={arr[np.argmax(bad)]}: tangent undefined"
            )
        out = d1 / speed[:, None]
        return out[0] if scalar else out

    # --- arc length -----------------------------------------------------------------
    def _speed(self, t: np.ndarray) -> np.ndarray:
        return np.linalg.norm(self._evaluate(t, 1), axis=1)

    def _integral(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Integral of |r'| from lo to hi (each shape (k,)), within one smooth piece."""
        half = 0.5 * (hi - lo)
        nodes = (0.5 * (hi + lo))[:, None] + half[:, None] * _GL_NODES[None, :]
        speeds = self._speed(nodes.ravel()).reshape(nodes.shape)
        return half * (speeds @ _GL_WEIGHTS)

    @cached_property
    def _length_table(self) -> _LengthTable:
        breaks = np.linspace(0.0, 1.0, self.n_pieces * _SUBDIVISIONS + 1)
        lengths = self._integral(breaks[:-1], breaks[1:])
        return _LengthTable(breaks, np.concatenate([[0.0], np.cumsum(lengths)]))

    @property
    def arc_length(self) -> float:
        """Total arc length L."""
        return float(self._length_table.cumulative[-1])

    def arc_length_at(self, t) -> np.ndarray:
        """Arc length from t = 0 to t: shape () or (n,)."""
        arr, scalar = self._parameters(t)
        table = self._length_table
        j = np.clip(np.searchsorted(table.breaks, arr, side="right") - 1, 0, table.breaks.size - 2)
        s = table.cumulative[j] + self._integral(table.breaks[j], arr)
        return s[0] if scalar else s

    def parameter_at(self, s) -> np.ndarray:
        """The parameter t with arc length s from the start (inverse of :meth:`arc_length_at`).

        Parameters
        ----------
        s : float or array_like, shape (n,)
            Arc lengths in [0, L]; wrapped modulo L on closed curves.

        Returns
        -------
        ndarray, shape () or (n,)
        """
        arr = np.asarray(s, dtype=float)
        scalar = arr.ndim == 0
        arr = np.atleast_1d(arr)
        total = self.arc_length
        if arr.ndim != 1 or not np.all(np.isfinite(arr)):
            raise ValueError("s must be a finite scalar or 1-D array")
        if self.closed:
            arr = np.where((arr >= 0.0) & (arr <= total), arr, np.mod(arr, total))
        elif np.any(arr < -1e-12 * total) or np.any(arr > total * (1 + 1e-12)):
            raise ValueError(f"s must lie in [0, {total}], got min {arr.min()} max {arr.max()}")
        arr = np.clip(arr, 0.0, total)
        table = self._length_table
        j = np.clip(
            np.searchsorted(table.cumulative, arr, side="right") - 1, 0, table.breaks.size - 2
        )
        lo, hi = table.breaks[j], table.breaks[j + 1]
        s_lo, s_hi = table.cumulative[j], table.cumulative[j + 1]
        t = lo + (arr - s_lo) / np.maximum(s_hi - s_lo, 1e-300) * (hi - lo)
        floor = 1e-14 * total
        for _ in range(_NEWTON_STEPS):
            residual = s_lo + self._integral(lo, t) - arr
            t = np.clip(t - residual / np.maximum(self._speed(t), floor), lo, hi)
        return t[0] if scalar else t

    # --- sampling -------------------------------------------------------------------
    def sample_arc_lengths(
        self, count: int | None = None, spacing: float | None = None, limit: int = MAX_SAMPLES
    ) -> np.ndarray:
        """Arc lengths of samples evenly spaced along the curve.

        Give exactly one of ``count`` and ``spacing``.

        Parameters
        ----------
        count : int, optional
            Number of samples n >= 1.  Open curves: s_k = k L / (n - 1), both ends included
            (n = 1: the midpoint).  Closed curves: s_k = k L / n (the start is not repeated).
        spacing : float, optional
            Target spacing h > 0.  The count is chosen so the actual spacing L / round(L / h)
            is closest to h: open curves get round(L / h) + 1 samples (a single midpoint
            sample when L < h / 2), closed curves max(1, round(L / h)).
        limit : int
            Refuse (ValueError) more samples than this, before making them.

        Returns
        -------
        ndarray, shape (n,)
        """
        if (count is None) == (spacing is None):
            raise ValueError(
                f"give exactly one of count and spacing, got count={count!r}, spacing={spacing!r}"
            )
        total = self.arc_length
        if count is not None:
            if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
                raise ValueError(f"count must be an integer >= 1, got {count!r}")
            n = int(count)
        else:
            h = _positive("spacing", spacing)
            ratio = total / h
            if ratio > limit:  # before rounding: total / h may not even fit an int
                raise ValueError(
                    f"spacing {spacing!r} gives {ratio:.3g} samples along a curve of length "
                    f"{total:.6g}, more than the limit of {limit}"
                )
            intervals = int(round(ratio))
            open_count = intervals + 1 if intervals > 0 else 1
            n = max(1, intervals) if self.closed else open_count
        if n > limit:
            given = (
                f"count {n}"
                if count is not None
                else f"spacing {spacing!r} gives {n} samples, which"
            )
            raise ValueError(f"{given} is more than the limit of {limit} samples")
        if self.closed:
            return total * np.arange(n) / n
        if n == 1:
            return np.array([0.5 * total])
        return total * np.arange(n) / (n - 1)

    def sample(
        self,
        count: int | None = None,
        spacing: float | None = None,
        frame: str = "frenet",
        curvature_tol: float = DEFAULT_CURVATURE_TOL,
        limit: int = MAX_SAMPLES,
    ) -> CurveSamples:
        """Samples evenly spaced in arc length, with unit tangents and frames.

        Parameters
        ----------
        count, spacing
            See :meth:`sample_arc_lengths` (exactly one).
        frame : {"frenet", "bishop"}
            3D frame mode (``frames.py``); ignored in 2D.
        curvature_tol : float
            See ``frames.frenet_frames``.
        limit : int
            See :meth:`sample_arc_lengths`.

        Returns
        -------
        CurveSamples
        """
        if frame not in FRAME_MODES:
            raise ValueError(f"frame must be one of {FRAME_MODES}, got {frame!r}")
        s = self.sample_arc_lengths(count=count, spacing=spacing, limit=limit)
        t = self.parameter_at(s)
        return CurveSamples(
            t=t,
            arc_length=s,
            fraction=s / self.arc_length,
            positions=self.position(t),
            tangents=self.tangent(t),
            frames=curve_frames(self, t, mode=frame, curvature_tol=curvature_tol),
        )


@dataclass(frozen=True, eq=False)
class Circle(Curve):
    """A circle, counter-clockwise about its normal (module Notes).

    Parameters
    ----------
    center : array_like, shape (d,)
        d in {2, 3}.
    radius : float
        > 0.
    normal : array_like, shape (3,), optional
        3D only (default (0, 0, 1)); normalised here.  Must be omitted in 2D.
    """

    center: np.ndarray
    radius: float
    normal: np.ndarray | None = None
    closed: bool = field(init=False, default=True)
    _e1: np.ndarray = field(init=False, repr=False)
    _e2: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        center = _vector("center", self.center)
        if center.size not in (2, 3):
            raise ValueError(f"center must have length 2 or 3, got {self.center!r}")
        radius = _positive("radius", self.radius)
        if center.size == 2:
            if self.normal is not None:
                raise ValueError(f"normal is 3D only, got {self.normal!r} for a 2D circle")
            normal, e1, e2 = None, np.array([1.0, 0.0]), np.array([0.0, 1.0])
        else:
            normal = _vector("normal", (0.0, 0.0, 1.0) if self.normal is None else self.normal, 3)
            length = np.linalg.norm(normal)
            if length == 0:
                raise ValueError(f"normal must be non-zero, got {self.normal!r}")
            normal = normal / length
            e1, e2 = _plane_basis(normal)
        for arr in (center, normal, e1, e2):
            if arr is not None:
                arr.setflags(write=False)
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "normal", normal)
        object.__setattr__(self, "_e1", e1)
        object.__setattr__(self, "_e2", e2)

    @property
    def dim(self) -> int:
        return int(self.center.size)

    @property
    def n_pieces(self) -> int:
        return 4

    def _evaluate(self, t: np.ndarray, nu: int) -> np.ndarray:
        w = 2.0 * math.pi
        theta = (w * t)[:, None]
        cos, sin = np.cos(theta), np.sin(theta)
        if nu == 0:
            return self.center + self.radius * (cos * self._e1 + sin * self._e2)
        if nu == 1:
            return w * self.radius * (-sin * self._e1 + cos * self._e2)
        return -(w * w) * self.radius * (cos * self._e1 + sin * self._e2)


@dataclass(frozen=True, eq=False)
class Helix(Curve):
    """A helix in 3D, turning counter-clockwise about its axis while rising along it.

    Parameters
    ----------
    center : array_like, shape (3,)
        Centre of the base circle.
    radius : float
        > 0.
    pitch : float
        Rise along the axis per turn (negative: descends; zero: the turns retrace one
        circle).
    turns : float
        Number of turns > 0.
    axis : array_like, shape (3,)
        Axis direction, default (0, 1, 0); normalised here.
    """

    center: np.ndarray
    radius: float
    pitch: float
    turns: float
    axis: np.ndarray = (0.0, 1.0, 0.0)
    closed: bool = field(init=False, default=False)
    _e1: np.ndarray = field(init=False, repr=False)
    _e2: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        center = _vector("center", self.center, 3)
        radius = _positive("radius", self.radius)
        turns = _positive("turns", self.turns)
        if (
            isinstance(self.pitch, bool)
            or not isinstance(self.pitch, (int, float, np.floating, np.integer))
            or not np.isfinite(self.pitch)
        ):
            raise ValueError(f"pitch must be a finite number, got {self.pitch!r}")
        axis = _vector("axis", self.axis, 3)
        length = np.linalg.norm(axis)
        if length == 0:
            raise ValueError(f"axis must be non-zero, got {self.axis!r}")
        axis = axis / length
        e1, e2 = _plane_basis(axis)
        for arr in (center, axis, e1, e2):
            arr.setflags(write=False)
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "pitch", float(self.pitch))
        object.__setattr__(self, "turns", turns)
        object.__setattr__(self, "axis", axis)
        object.__setattr__(self, "_e1", e1)
        object.__setattr__(self, "_e2", e2)

    @property
    def dim(self) -> int:
        return 3

    @property
    def n_pieces(self) -> int:
        return max(1, math.ceil(4 * self.turns))

    def _evaluate(self, t: np.ndarray, nu: int) -> np.ndarray:
        w = 2.0 * math.pi * self.turns
        rise = self.pitch * self.turns
        theta = (w * t)[:, None]
        cos, sin = np.cos(theta), np.sin(theta)
        if nu == 0:
            return (
                self.center
                + self.radius * (cos * self._e1 + sin * self._e2)
                + (rise * t)[:, None] * self.axis
            )
        if nu == 1:
            return w * self.radius * (-sin * self._e1 + cos * self._e2) + rise * self.axis
        return -(w * w) * self.radius * (cos * self._e1 + sin * self._e2)
