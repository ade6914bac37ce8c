"""Termination events of streamline integration, kept apart from the stepping.

The integrator (``integrate.py``) advances many *heads* at once.  Heads come in
pairs: head ``2k`` integrates forward from seed ``k`` and head ``2k + 1``
backward, so ``head ^ 1`` is the partner of ``head``.  After every accepted
step it hands the events a :class:`StepContext` describing the step of each
head, and each event answers with a :class:`Hit`: which heads stop, and how
much of the last segment they keep.  Every event is a small callable object
with a ``reason`` from :data:`REASONS`.

Notes
-----
The kept fraction ``f`` of a segment from ``start`` to ``end``: ``f = 1`` keeps
``end`` as the last vertex, ``0 < f < 1`` ends the line at
``start + f (end - start)`` (or at ``Hit.points`` when the event supplies the
clipped points itself), ``f = 0`` drops the step.  When several events stop a
head in the same step, the smallest fraction wins; ties go to the event listed
first.

Before the first step the events are also asked once about the seeds
themselves, with ``start == end`` and ``steps == 0`` (a seed outside the
bounds, at a stagnation point or too close to an existing line stops there).
"""

from __future__ import annotations

import math
from typing import NamedTuple, Protocol

import numpy as np

__all__ = [
    "REASONS",
    "REASON_CODE",
    "StepContext",
    "Hit",
    "Event",
    "Bounds",
    "Stagnation",
    "MaxSteps",
    "MaxLength",
    "LoopClosure",
    "Proximity",
    "row_sqnorm",
]

REASONS = ("bounds", "stagnation", "max_steps", "max_length", "loop", "proximity")
"""Why a direction of a streamline stopped (fixed enumeration, index = code)."""

REASON_CODE = {name: code for code, name in enumerate(REASONS)}


def row_dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot products of (n, d) arrays, shape (n,) (a BLAS call, faster than einsum)."""
    return (a * b) @ np.ones(a.shape[1])


def row_sqnorm(a: np.ndarray) -> np.ndarray:
    """Row-wise squared norms of an (n, d) array, shape (n,)."""
    return np.square(a) @ np.ones(a.shape[1])


class StepContext(NamedTuple):
    """One accepted step of n heads.

    Attributes
    ----------
    heads : ndarray of int, shape (n,)
        Global head indices (``head // 2`` is the seed, ``head % 2`` the
        direction: 0 forward, 1 backward).
    start, end : ndarray, shape (n, d)
        Position before and after the step.
    start_velocity : ndarray, shape (n, d)
        Velocity u at ``start``.
    velocity : ndarray, shape (n, d)
        Velocity u at ``end``.
    speed : ndarray, shape (n,)
        ``|u|`` at ``end``.
    length : ndarray, shape (n,)
        Arc length (sum of chords) travelled before this step.
    segment : ndarray, shape (n,)
        Chord length ``|end - start|``.
    step : ndarray, shape (n,)
        Arc-length step h that was taken (the chord is about h).
    steps : ndarray of int, shape (n,)
        Accepted steps including this one.
    positions : ndarray, shape (M, d)
        Position of every head after this step (the last vertex of heads that
        stopped earlier); read only.
    """

    heads: np.ndarray
    start: np.ndarray
    end: np.ndarray
    start_velocity: np.ndarray
    velocity: np.ndarray
    speed: np.ndarray
    length: np.ndarray
    segment: np.ndarray
    step: np.ndarray
    steps: np.ndarray
    positions: np.ndarray


class Hit(NamedTuple):
    """Answer of an event for the n heads of a :class:`StepContext`.

    Attributes
    ----------
    stop : ndarray of bool, shape (n,)
    fraction : ndarray, shape (n,)
        Kept fraction of the last segment, in [0, 1] (only read where ``stop``).
    points : ndarray, shape (n, d) or None
        Exact last vertex where ``0 < fraction < 1`` (e.g. clipped to a face
        of the box); None lets the integrator interpolate.
    """

    stop: np.ndarray
    fraction: np.ndarray
    points: np.ndarray | None = None


class Event(Protocol):
    """A termination rule: ``event(ctx) -> Hit | None`` (None: nobody stops)."""

    reason: str
    stops_partner: bool

    def __call__(self, ctx: StepContext) -> Hit | None: ...


def _kept_all(stop: np.ndarray) -> Hit | None:
    if not stop.any():
        return None
    return Hit(stop, np.ones(stop.shape[0]))


def _dropped_all(stop: np.ndarray) -> Hit | None:
    if not stop.any():
        return None
    return Hit(stop, np.zeros(stop.shape[0]))


class Bounds:
    """Stop on leaving the axis-aligned box; the last segment is clipped to it.

    Parameters
    ----------
    lower, upper : array_like, shape (d,)
        Corners of the box (``lower < upper``).

    Notes
    -----
    For a segment leaving the box the kept fraction is
    ``min over violated faces of (face - start_i) / (end_i - start_i)``; the
    clipped point is then clamped onto the box so it lies on the face exactly.
    """

    reason = "bounds"
    stops_partner = False

    def __init__(self, lower, upper):
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)

    def __call__(self, ctx: StepContext) -> Hit | None:
        end = ctx.end
        above = end > self.upper
        below = end < self.lower
        outside = above | below
        stop = outside.any(axis=1)
        if not stop.any():
            return None
        start = ctx.start[stop]
        delta = end[stop] - start
        face = np.where(above[stop], self.upper, self.lower)
        with np.errstate(divide="ignore", invalid="ignore"):
            t_axis = np.where(outside[stop], (face - start) / delta, np.inf)
        t = np.clip(t_axis.min(axis=1), 0.0, 1.0)
        clipped = np.clip(start + t[:, None] * delta, self.lower, self.upper)
        fraction = np.ones(stop.shape[0])
        fraction[stop] = t
        points = end.copy()
        points[stop] = clipped
        return Hit(stop, fraction, points)


class Stagnation:
    """Stop at a stagnation point of the field.

    Parameters
    ----------
    min_speed : float
        A vertex where ``|u| < min_speed`` ends the line (the vertex is kept).

    Notes
    -----
    In arc-length parametrisation a head does not slow down near a stagnation
    point: it steps over it and the direction field flips, or the stages
    cancel and it stalls.  So two more tests stop a head: a step whose end
    velocity points against its start velocity (``u_start . u_end < 0``, a
    turn of more than 90 degrees in one step; the step is dropped), and a step
    whose chord is shorter than half the step h (a smooth line turns by more
    than 200 degrees within one step for that; the vertex is kept).  A step
    ending at a non-finite position or velocity is dropped and stops the head
    as well: the field gives no direction there.
    """

    reason = "stagnation"
    stops_partner = False

    def __init__(self, min_speed: float):
        self.min_speed = float(min_speed)

    def __call__(self, ctx: StepContext) -> Hit | None:
        slow = (ctx.speed < self.min_speed) | (ctx.segment < 0.5 * ctx.step)
        flip = ~(row_dot(ctx.start_velocity, ctx.velocity) >= 0)  # also NaN
        flip |= ~np.isfinite(ctx.segment)
        stop = slow | flip
        if not stop.any():
            return None
        return Hit(stop, np.where(flip, 0.0, 1.0))


class MaxSteps:
    """Stop after ``max_steps`` accepted steps in one direction."""

    reason = "max_steps"
    stops_partner = False

    def __init__(self, max_steps: int):
        self.max_steps = int(max_steps)

    def __call__(self, ctx: StepContext) -> Hit | None:
        return _kept_all(ctx.steps >= self.max_steps)


class MaxLength:
    """Stop at arc length ``max_length`` in one direction (last chord shortened)."""

    reason = "max_length"
    stops_partner = False

    def __init__(self, max_length: float):
        self.max_length = float(max_length)

    def __call__(self, ctx: StepContext) -> Hit | None:
        total = ctx.length + ctx.segment
        stop = total >= self.max_length
        if not stop.any():
            return None
        with np.errstate(divide="ignore", invalid="ignore"):
            fraction = np.where(ctx.segment > 0, (self.max_length - ctx.length) / ctx.segment, 0.0)
        return Hit(stop, np.clip(fraction, 0.0, 1.0))


class LoopClosure:
    """Stop both directions of a line when their heads meet: the line is closed.

    Parameters
    ----------
    tolerance : float
        Distance under which a head is said to reach its partner.
    n_heads : int
        Number of heads M (the event keeps one flag per head).
    within_step : bool
        Use ``min(tolerance, step)`` (the step just taken) instead of
        ``tolerance`` for the reach and for the travel that arms a head:
        turn-limited RK4 takes steps much shorter than the tolerance where a
        line curls, and its heads then meet within a step (the closing chord
        a few steps long, not the tolerance) and close loops whose length is
        under ``pi * tolerance`` after one turn, not several.

    Notes
    -----
    The forward and backward heads of a closed streamline travel towards each other around the
    loop. A head is *armed* once it has been farther than ``2 * tolerance`` from its partner, or
    has travelled ``pi * tolerance`` (so loops smaller than the tolerance close too); an armed
    head whose last segment passes within ``tolerance`` of the partner's position stops there
    and its partner stops too (with ``within_step``, the step's length where it is shorter than
    ``tolerance``, for both the travel and the reach). The stopping head keeps its new vertex
    only if it has not passed the partner, so the closing chord (last vertex back to the first)
    follows the flow; every vertex stays an integrated point. A head whose partner stopped at
    the seed (e.g. the seed lies on the box) closes when it returns to the seed. Heads never
    meet on an open line, so the test cannot close a straight or spiralling line unless it comes
    back within ``tolerance`` of the other head.
    """

    reason = "loop"
    stops_partner = True

    def __init__(self, tolerance: float, n_heads: int, within_step: bool = False):
        self.tolerance = float(tolerance)
        self.within_step = bool(within_step)
        self.armed = np.zeros(n_heads, dtype=bool)
        self._hit = np.zeros(n_heads, dtype=bool)

    def __call__(self, ctx: StepContext) -> Hit | None:
        heads = ctx.heads
        other = ctx.positions[heads ^ 1]
        armed = self.armed[heads]
        gap = ctx.end - other
        away = row_sqnorm(gap) > (2.0 * self.tolerance) ** 2
        reach = np.minimum(self.tolerance, ctx.step) if self.within_step else self.tolerance
        self.armed[heads] = armed | away | (ctx.length + ctx.segment > math.pi * reach)
        if not armed.any():
            return None
        seg = ctx.end - ctx.start
        rel = other - ctx.start
        seg2 = row_sqnorm(seg)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(seg2 > 0, row_dot(rel, seg) / seg2, 0.0)
        t = np.clip(t, 0.0, 1.0)
        miss = rel - t[:, None] * seg
        stop = armed & (row_sqnorm(miss) < reach**2)
        if not stop.any():
            return None
        # Never run past the partner, so the closing chord follows the flow:
        # keep the new vertex only when the partner lies beyond it (t = 1);
        # when both heads of a pair pass each other in one step, both drop it.
        self._hit[heads] = stop
        both = stop & self._hit[heads ^ 1]
        self._hit[heads] = False
        fraction = np.where((t >= 1.0) & ~both, 1.0, 0.0)
        return Hit(stop, fraction)


class Proximity:
    """Stop a head whose step ends closer than ``radius`` to the lines accepted so far.

    Parameters
    ----------
    occupied : object
        Answers ``occupied.near(x, y, radius)`` (2D): whether a vertex of an accepted line
        lies closer than ``radius`` to (x, y) (an ``evenly_spaced.OccupancyGrid``).
    radius : float
        ``d_test``: every kept vertex stays at least this far from every accepted vertex.

    Notes
    -----
    The step that comes too close is dropped (fraction 0), so every kept vertex is at least
    ``radius`` from every accepted vertex.
    """

    reason = "proximity"
    stops_partner = False

    def __init__(self, occupied, radius: float):
        self.occupied = occupied
        self.radius = float(radius)

    def __call__(self, ctx: StepContext) -> Hit | None:
        near = [self.occupied.near(x, y, self.radius) for x, y in ctx.end.tolist()]
        return _dropped_all(np.array(near, dtype=bool))
