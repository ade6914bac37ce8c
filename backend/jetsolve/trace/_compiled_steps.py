"""One step of one head, in numba: the kernels of ``steppers.py``, per head.

RK4, turn-limited RK4 and a DOPRI5 attempt for head k of the (2, 3) arrays of a seed's two
heads (positions, velocities, new positions, new velocities), with the reference's arithmetic
in the same order (sums component by component, the error estimate stage by stage, no
arccos), so both give bitwise the same points.  The parameters come in the float array P
(layout below, filled by ``_compiled.param_array``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from jetsolve.trace._compiled_field import velocity_at

__all__ = [
    "OPTIONS",
    "P_ADAPTIVE",
    "P_ATOL",
    "P_HAS_BOUNDS",
    "P_HI",
    "P_LO",
    "P_LOOP_TOL",
    "P_MAX_LENGTH",
    "P_MAX_STEP",
    "P_MAX_STEPS",
    "P_MIN_SPEED",
    "P_MIN_STEP",
    "P_PROXIMITY",
    "P_RTOL",
    "P_SIZE",
    "P_STEP",
    "P_TURN_CHORD",
    "P_TURN_MAX_GROWTH",
    "P_TURN_MIN_STEP",
    "dopri5_head_step",
    "first_turn_step",
    "rk4_head_step",
    "turn_limited_step",
]

# Layout of the float parameter array P (see _compiled.param_array).
P_STEP, P_RTOL, P_ATOL, P_MAX_LENGTH, P_MIN_SPEED, P_LOOP_TOL, P_MAX_STEP, P_MIN_STEP = range(8)
P_LO = 8  # 3 entries
P_HI = 11  # 3 entries
P_HAS_BOUNDS, P_ADAPTIVE, P_MAX_STEPS, P_PROXIMITY = 14, 15, 16, 17
# Turn-limited RK4 (steppers.turn_limited_steps): 0 in P_TURN_CHORD means fixed steps; the
# limit as a distance between unit vectors, the shortest step, the growth per step.
P_TURN_CHORD, P_TURN_MIN_STEP, P_TURN_MAX_GROWTH = 18, 19, 20
P_SIZE = 21

# The DOPRI5 controller's constants (steppers.SAFETY, MIN_FACTOR, MAX_FACTOR; a test checks
# they agree): numba compiles them in, and its cache would not see a change in another module.
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
_TINY = float(np.finfo(float).tiny)

#: Options of every tracing kernel.  IEEE division (``error_model="numpy"``): a zero division
#: gives inf or NaN, as numpy does in the reference.  nogil: a server thread tracing must not
#: hold the event loop (sending batches, reading edits) up.
OPTIONS = dict(cache=True, error_model="numpy", nogil=True)


@njit(**OPTIONS)
def _direction(src, r, sign, K, i):
    """K[i] = sign src[r] / |src[r]| (|u| floored at the smallest normal float)."""
    speed = np.sqrt(src[r, 0] * src[r, 0] + src[r, 1] * src[r, 1] + src[r, 2] * src[r, 2])
    f = sign / max(speed, _TINY)
    K[i, 0] = src[r, 0] * f
    K[i, 1] = src[r, 1] * f
    K[i, 2] = src[r, 2] * f


@njit(**OPTIONS)
def rk4_head_step(V, G, T0, S0, T1, S1, x, u, xn, un, k, h, sign, b, K, W, acc):
    """One RK4 step of head k: xn[k], un[k] from x[k], u[k]. W[0] is the stage point."""
    _direction(u, k, sign, K, 0)
    hh = 0.5 * h
    for c in range(3):
        W[0, c] = x[k, c] + hh * K[0, c]
    velocity_at(V, G, T0, S0, T1, S1, W[0, 0], W[0, 1], W[0, 2], un, k, acc)
    _direction(un, k, sign, K, 1)
    for c in range(3):
        W[0, c] = x[k, c] + hh * K[1, c]
    velocity_at(V, G, T0, S0, T1, S1, W[0, 0], W[0, 1], W[0, 2], un, k, acc)
    _direction(un, k, sign, K, 2)
    for c in range(3):
        W[0, c] = x[k, c] + h * K[2, c]
    velocity_at(V, G, T0, S0, T1, S1, W[0, 0], W[0, 1], W[0, 2], un, k, acc)
    _direction(un, k, sign, K, 3)
    for c in range(3):
        xn[k, c] = x[k, c] + h * (b[0] * K[0, c] + b[1] * K[1, c] + b[2] * K[2, c] + b[3] * K[3, c])
    velocity_at(V, G, T0, S0, T1, S1, xn[k, 0], xn[k, 1], xn[k, 2], un, k, acc)


@njit(**OPTIONS)
def turn_limited_step(u, un, k, h, P):
    """steppers.turn_limited_steps for head k: the step after one of h from u[k] to un[k]."""
    fu = 1.0 / max(np.sqrt(u[k, 0] * u[k, 0] + u[k, 1] * u[k, 1] + u[k, 2] * u[k, 2]), _TINY)
    fn = 1.0 / max(np.sqrt(un[k, 0] * un[k, 0] + un[k, 1] * un[k, 1] + un[k, 2] * un[k, 2]), _TINY)
    sq = 0.0
    for c in range(3):
        d = u[k, c] * fu - un[k, c] * fn
        sq = d * d if c == 0 else sq + d * d
    factor = SAFETY * P[P_TURN_CHORD] / np.sqrt(sq)
    factor = 1.0 if np.isnan(factor) else min(factor, P[P_TURN_MAX_GROWTH])
    return min(max(h * factor, P[P_TURN_MIN_STEP]), P[P_STEP])


@njit(**OPTIONS)
def first_turn_step(V, G, T0, S0, T1, S1, x, u, un, k, sign, P, K, W, acc):
    """steppers.first_turn_steps for head k (un[k] is scratch)."""
    step = P[P_STEP]
    _direction(u, k, sign, K, 0)
    for c in range(3):
        W[0, c] = x[k, c] + 0.5 * step * K[0, c]
    velocity_at(V, G, T0, S0, T1, S1, W[0, 0], W[0, 1], W[0, 2], un, k, acc)
    return turn_limited_step(u, un, k, 0.5 * step, P)


@njit(**OPTIONS)
def dopri5_head_step(
    V,
    G,
    T0,
    S0,
    T1,
    S1,
    x,
    u,
    xn,
    un,
    k,
    h,
    sign,
    a,
    e,
    exponent,
    rtol,
    atol,
    max_step,
    dim,
    K,
    W,
    acc,
):
    """One attempt of head k; returns (accepted, next step).

    xn[k], un[k]: the new point and u there.
    """
    stages = a.shape[0]
    _direction(u, k, sign, K, 0)
    for i in range(1, stages):
        for c in range(3):
            incr = a[i, 0] * K[0, c]
            for j in range(1, i):
                if a[i, j] != 0.0:
                    incr = incr + a[i, j] * K[j, c]
            W[0, c] = x[k, c] + h * incr
        velocity_at(V, G, T0, S0, T1, S1, W[0, 0], W[0, 1], W[0, 2], un, k, acc)
        _direction(un, k, sign, K, i)
    # FSAL: the last stage point is the new point and un[k] the velocity there.
    total = 0.0
    for c in range(dim):
        err = 0.0
        for i in range(stages):
            err += e[i] * K[i, c]
        err *= h
        scale = atol + rtol * max(abs(x[k, c]), abs(W[0, c]))
        total += (err / scale) ** 2
    for c in range(3):
        xn[k, c] = W[0, c]
    norm = np.sqrt(total / dim)
    accepted = not (norm > 1.0)
    factor = SAFETY * norm ** (-exponent) if norm > 0 else MAX_FACTOR
    factor = min(max(factor, MIN_FACTOR), MAX_FACTOR)
    if not accepted:
        factor = min(factor, 1.0)
    return accepted, min(max(h * factor, 0.0), max_step)
