"""One Runge-Kutta step of many heads at once, in arc length: RK4, turn-limited RK4, DOPRI5.

Notes
-----
A head moves along ``dx/ds = sign * u(x) / |u(x)|`` (``integrate.py``): every stage
direction is a unit vector, so a step h moves it by about h world units.

Every head carries its own step size.  RK4 uses a fixed step, or with
``max_turn`` a step limited by the line's turn, aiming at a turn of
``max_turn`` (radians) per step where the line curls: from the turn of the
step just taken (between the directions of u at its start and at its end,
measured as the distance c between the two unit vectors, 2 sin(turn / 2))::

    h_new = clip(h min(0.9 c_max / c, 2), step / 16, step),   c_max = 2 sin(max_turn / 2)

and for the first step the turn over half a step from the seed (one field
call more per head).  The step follows the last step's turn, so where the
curvature rises quickly (next to a saddle) or at the ``step / 16`` floor a
vertex turns more than ``max_turn``: about twice that next to the saddles of
the 2D vortex pair.  Loops close once the heads are within ``min(tolerance,
step)`` of each other (``LoopClosure(within_step=True)``), so the closing chord
is a few steps long at most.  Every step is accepted, so the steps, and the
lines, change continuously with the field (a grid's interpolation error moves
the vertices by as little as with fixed steps); ``step / 16`` bounds the cost
at a vortex core or a saddle narrower than that.  The vertices are the steps'
ends: fixed steps draw a core whose radius is near the step as a polygon,
turn-limited ones as a curve.

Dormand-Prince 5(4) adapts the step with the usual controller (as
``scipy.integrate.RK45``)::

    err   = h sum_i e_i k_i,  scale = atol + rtol max(|x|, |x_new|)
    norm  = sqrt(mean((err / scale)^2))           (per head, over components)
    h_new = h clip(0.9 norm^(-1/5), 0.2, 10)      (at most h after a rejection)

accepting the step when ``norm <= 1`` and capping h at ``max_step``.

``_compiled_steps.py`` takes the same steps in numba, one head at a time, with the
arithmetic in the same order (sums component by component, the error estimate stage by
stage), so both give bitwise the same points.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from jetsolve.trace.butcher import DOPRI5, RK4
from jetsolve.trace.termination import row_sqnorm

__all__ = [
    "TURN_MAX_GROWTH",
    "TURN_MIN_STEP_RATIO",
    "StepOutcome",
    "dopri5_step",
    "first_turn_steps",
    "rk4_step",
    "turn_chord",
    "turn_limited_steps",
]

Velocity = Callable[[np.ndarray], np.ndarray]

#: DOPRI5's controller: safety factor, and the bounds of a step's change per attempt.
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
#: A turn-limited RK4 step (TraceParams.max_turn) is never shorter than this times params.step.
TURN_MIN_STEP_RATIO = 1.0 / 16.0
#: Growth of a turn-limited step per accepted step, at most.
TURN_MAX_GROWTH = 2.0
_TINY = float(np.finfo(float).tiny)


class StepOutcome(NamedTuple):
    """Result of one step of m heads.

    Attributes
    ----------
    points : ndarray, shape (m, d)
        New positions (unchanged where the step was rejected).
    velocity : ndarray, shape (m, d)
        u at ``points``.
    accepted : ndarray of bool, shape (m,)
    next_step : ndarray, shape (m,)
        Step size proposed for the next attempt.
    """

    points: np.ndarray
    velocity: np.ndarray
    accepted: np.ndarray
    next_step: np.ndarray


def _direction(u, sign):
    speed = np.sqrt(row_sqnorm(u))
    return u * (sign / np.maximum(speed, _TINY))[:, None]


def rk4_step(velocity: Velocity, x, u, h, sign) -> StepOutcome:
    """One classical Runge-Kutta step in arc length for every head.

    Parameters
    ----------
    velocity : callable
        ``(m, d) -> (m, d)``.
    x, u : ndarray, shape (m, d)
        Positions and the velocity there.
    h : ndarray, shape (m,)
        Steps (arc length).
    sign : ndarray, shape (m,)
        +1 forward, -1 backward.

    Returns
    -------
    StepOutcome
        Every step is accepted; ``velocity`` is u at the new points (4 field
        calls per step in all: 3 stages and the new point).
    """
    sign = np.asarray(sign, dtype=float)
    hc = h[:, None]
    k1 = _direction(u, sign)
    k2 = _direction(velocity(x + 0.5 * hc * k1), sign)
    k3 = _direction(velocity(x + 0.5 * hc * k2), sign)
    k4 = _direction(velocity(x + hc * k3), sign)
    b = RK4.b
    x_new = x + hc * (b[0] * k1 + b[1] * k2 + b[2] * k3 + b[3] * k4)
    return StepOutcome(x_new, velocity(x_new), np.ones(x.shape[0], dtype=bool), h)


def turn_chord(max_turn: float) -> float:
    """The distance between two unit vectors ``max_turn`` radians apart (the steps' limit)."""
    return 2.0 * math.sin(0.5 * max_turn)


def _unit_rows(u):
    """Rows of ``u`` over their norms, summed component by component as the compiled tracer does."""
    sq = u[:, 0] * u[:, 0]
    for c in range(1, u.shape[1]):
        sq = sq + u[:, c] * u[:, c]
    return u * (1.0 / np.maximum(np.sqrt(sq), _TINY))[:, None]


def turn_limited_steps(u, u_new, h, max_turn: float, step: float) -> np.ndarray:
    """The steps after RK4 steps of length ``h`` from velocity ``u`` to ``u_new`` (module notes).

    The turn is measured as the distance between the two directions (unit
    vectors; 2 sin(turn / 2), no arccos, so that the compiled tracer rounds
    alike); ``h`` is scaled by 0.9 times its limit over it, at most doubled,
    within ``[step / 16, step]``. A NaN distance (a non-finite velocity, for
    the events to end the head) keeps ``h``.
    """
    d = _unit_rows(u) - _unit_rows(u_new)
    sq = d[:, 0] * d[:, 0]
    for c in range(1, d.shape[1]):
        sq = sq + d[:, c] * d[:, c]
    with np.errstate(invalid="ignore", divide="ignore"):
        factor = SAFETY * turn_chord(max_turn) / np.sqrt(sq)
    factor = np.where(np.isnan(factor), 1.0, np.minimum(factor, TURN_MAX_GROWTH))
    return np.minimum(np.maximum(h * factor, TURN_MIN_STEP_RATIO * step), step)


def first_turn_steps(velocity: Velocity, x, u, sign, max_turn: float, step: float) -> np.ndarray:
    """The first turn-limited steps from ``x`` (velocity ``u``), as after a step of ``step / 2``.

    One field call: u half a step along the direction at ``x``; the curvature
    of that half step sets the first step (at most ``step``).
    """
    probe = velocity(x + 0.5 * step * _direction(u, np.asarray(sign, dtype=float)))
    return turn_limited_steps(u, probe, np.full(x.shape[0], 0.5 * step), max_turn, step)


def dopri5_step(
    velocity: Velocity, x, u, h, sign, rtol, atol, max_step, min_step=0.0
) -> StepOutcome:
    """One adaptive Dormand-Prince 5(4) attempt in arc length for every head.

    Parameters
    ----------
    velocity : callable
        ``(m, d) -> (m, d)``.
    x, u : ndarray, shape (m, d)
        Positions and the velocity there.
    h : ndarray, shape (m,)
        Steps to attempt.
    sign : ndarray, shape (m,)
        +1 forward, -1 backward.
    rtol, atol : float
    max_step : float
        Cap of the proposed steps.
    min_step : float
        Floor of the proposed steps.

    Returns
    -------
    StepOutcome
        Rejected heads keep their position and get a smaller ``next_step``.
        Six field calls per attempt (FSAL: the seventh stage is u at the new
        point).
    """
    sign = np.asarray(sign, dtype=float)
    tab = DOPRI5
    s = tab.stages
    k = np.empty((s,) + x.shape)
    k[0] = _direction(u, sign)
    hc = h[:, None]
    a = tab.a
    for i in range(1, s):
        incr = a[i, 0] * k[0]
        for j in range(1, i):
            if a[i, j] != 0.0:
                incr = incr + a[i, j] * k[j]
        y = x + hc * incr
        raw = velocity(y)
        k[i] = _direction(raw, sign)
    # FSAL: the last row of a is b, so the last stage point is x_new and its
    # velocity is u there.
    x_new, u_new = y, raw
    err = tab.e[0] * k[0]
    for i in range(1, s):
        err = err + tab.e[i] * k[i]
    err = hc * err
    scale = atol + rtol * np.maximum(np.abs(x), np.abs(x_new))
    norm = np.sqrt(np.mean((err / scale) ** 2, axis=1))
    # A non-finite estimate is accepted, so the events see the bad point (and stop the head).
    accepted = ~(norm > 1.0)
    # libm's pow head by head, as the compiled stepper calls it: numpy's vectorised power
    # differs from it in the last bit on some CPUs (its AVX-512 loops), and a step size one
    # bit off sends the two tracers down different paths
    exponent = -1.0 / (tab.error_order + 1)
    positive = norm > 0
    factor = np.full(norm.shape, MAX_FACTOR)
    factor[positive] = [SAFETY * math.pow(n, exponent) for n in norm[positive].tolist()]
    factor = np.clip(factor, MIN_FACTOR, MAX_FACTOR)
    factor = np.where(accepted, factor, np.minimum(factor, 1.0))
    next_step = np.clip(h * factor, min_step, max_step)
    points = np.where(accepted[:, None], x_new, x)
    vel = np.where(accepted[:, None], u_new, u)
    return StepOutcome(points, vel, accepted, next_step)
