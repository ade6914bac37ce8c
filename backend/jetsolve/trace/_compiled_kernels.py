"""Compiled (numba) streamline tracing: both directions of a seed, termination events.

The rules are those of the reference (``integrate.py`` and ``termination.py``),
transcribed per head instead of per array of heads (the steps: ``_compiled_steps.py``):

- a seed is traced by two heads, forward and backward, advanced in lock step
  (one attempt each per iteration), because loop closure compares a head with
  its partner's position after the same iteration, as the reference does;
- after every accepted step the events are checked in the reference's order
  (bounds, proximity, loop, max length, stagnation, max steps); the smallest
  kept fraction wins, ties go to the event listed first; loop closure also
  stops the partner; a DOPRI5 step collapsing below ``min_step`` is stagnation;
- the kept fraction decides the last vertex exactly as in ``trace_heads``;
- proximity (evenly spaced lines) reads a grid of the accepted vertices in cells
  (``near``, the compiled ``evenly_spaced.OccupancyGrid``).

No Python runs per step: a batch of seeds is one call (``trace_seeds``, parallel over
seeds); ``_compiled_evenly_spaced.py`` traces evenly spaced lines one after another with
``trace_pair``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from jetsolve.trace._compiled_field import velocity_at
from jetsolve.trace._compiled_steps import (
    OPTIONS,
    P_ADAPTIVE,
    P_ATOL,
    P_HAS_BOUNDS,
    P_HI,
    P_LO,
    P_LOOP_TOL,
    P_MAX_LENGTH,
    P_MAX_STEP,
    P_MAX_STEPS,
    P_MIN_SPEED,
    P_MIN_STEP,
    P_PROXIMITY,
    P_RTOL,
    P_STEP,
    P_TURN_CHORD,
    dopri5_head_step,
    first_turn_step,
    rk4_head_step,
    turn_limited_step,
)
from jetsolve.trace.termination import REASON_CODE

__all__ = [
    "insert",
    "join_pair",
    "near",
    "trace_pair",
    "trace_seeds",
]

BOUNDS = REASON_CODE["bounds"]
STAGNATION = REASON_CODE["stagnation"]
MAX_STEPS = REASON_CODE["max_steps"]
MAX_LENGTH = REASON_CODE["max_length"]
LOOP = REASON_CODE["loop"]
PROXIMITY = REASON_CODE["proximity"]

#: A kept fraction at most this is 0: the step is dropped, not cut.
CUT_EPS = 1e-12


@njit(**OPTIONS)
def cell_index(v, origin, inv, n):
    c = np.int64(np.floor((v - origin) * inv)) if np.isfinite(v) else 0
    return min(max(c, 0), n - 1)


@njit(**OPTIONS)
def near(head, nxt, pts, geom, x0, x1, radius):
    """True when an accepted vertex lies closer than radius to (x0, x1).

    geom = (origin x, origin y, 1 / cell, cells x, cells y) of the grid of vertex lists.
    """
    n0 = np.int64(geom[3])
    n1 = np.int64(geom[4])
    cx = cell_index(x0, geom[0], geom[2], n0)
    cy = cell_index(x1, geom[1], geom[2], n1)
    reach = np.int64(np.ceil(radius * geom[2]))
    r2 = radius * radius
    for gx in range(max(cx - reach, 0), min(cx + reach, n0 - 1) + 1):
        for gy in range(max(cy - reach, 0), min(cy + reach, n1 - 1) + 1):
            p = head[gx * n1 + gy]
            while p >= 0:
                dx = pts[p, 0] - x0
                dy = pts[p, 1] - x1
                if dx * dx + dy * dy < r2:
                    return True
                p = nxt[p]
    return False


@njit(**OPTIONS)
def insert(head, nxt, pts, geom, p):
    """Put vertex p into the list of its cell."""
    n1 = np.int64(geom[4])
    cx = cell_index(pts[p, 0], geom[0], geom[2], np.int64(geom[3]))
    cy = cell_index(pts[p, 1], geom[1], geom[2], n1)
    c = cx * n1 + cy
    nxt[p] = head[c]
    head[c] = p


@njit(**OPTIONS)
def _bounds_fraction(xs, i, xe, j, P, dim):
    """Kept fraction of the segment xs[i] -> xe[j] inside the box (inf when xe[j] is inside)."""
    t = np.inf
    outside = False
    for a in range(dim):
        if xe[j, a] > P[P_HI + a]:
            face = P[P_HI + a]
        elif xe[j, a] < P[P_LO + a]:
            face = P[P_LO + a]
        else:
            continue
        outside = True
        ta = (face - xs[i, a]) / (xe[j, a] - xs[i, a])
        if np.isnan(ta):
            return np.nan
        t = min(t, ta)
    if not outside:
        return np.inf
    return min(max(t, 0.0), 1.0)


@njit(**OPTIONS)
def _speed(u, r):
    return np.sqrt(u[r, 0] * u[r, 0] + u[r, 1] * u[r, 1] + u[r, 2] * u[r, 2])


@njit(**OPTIONS)
def _initial_code(x, u, P, qhead, qnext, qpts, qgeom, use_q, dim):
    """Event of a seed itself, or -1 (a zero-length step: x[0] is the seed, u[0] u there)."""
    code = -1
    best = np.inf
    if P[P_HAS_BOUNDS] > 0:
        f = _bounds_fraction(x, 0, x, 0, P, dim)
        if f < best:
            code, best = BOUNDS, f
    near_line = use_q and near(qhead, qnext, qpts, qgeom, x[0, 0], x[0, 1], P[P_PROXIMITY])
    if near_line and best > 0.0:
        code, best = PROXIMITY, 0.0
    flip = not (u[0, 0] * u[0, 0] + u[0, 1] * u[0, 1] + u[0, 2] * u[0, 2] >= 0)
    if _speed(u, 0) < P[P_MIN_SPEED] or flip:
        f = 0.0 if flip else 1.0
        if f < best:
            code, best = STAGNATION, f
    return code


@njit(**OPTIONS)
def trace_pair(
    V,
    G,
    T0,
    S0,
    T1,
    S1,
    seed,
    P,
    b4,
    a7,
    e7,
    exponent,
    qhead,
    qnext,
    qpts,
    qgeom,
    use_q,
    hp,
    hs,
    cnt,
    reason,
):
    """Trace the forward (head 0) and backward (head 1) halves of the line through seed (3,).

    hp (2, cap, 3), hs (2, cap): vertices and speeds per head (the seed first);
    cnt (2,), reason (2,): vertex counts and stop codes.  cap >= max_steps + 1.
    """
    dim = np.int64(G[1])
    x = np.empty((2, 3))
    u = np.empty((2, 3))
    xn = np.empty((2, 3))
    un = np.empty((2, 3))
    pos = np.empty((2, 3))
    cut = np.empty((2, 3))
    K = np.empty((7, 3))
    W = np.empty((2, 3))  # W[0]: stage points; W[1]: velocity at a cut vertex
    acc = np.zeros((1, 3))
    for c in range(3):
        x[0, c] = seed[c]
    velocity_at(V, G, T0, S0, T1, S1, seed[0], seed[1], seed[2], u, 0, acc)
    for k in range(2):
        for c in range(3):
            x[k, c] = seed[c]
            u[k, c] = u[0, c]
            pos[k, c] = seed[c]
            hp[k, 0, c] = seed[c]
        hs[k, 0] = _speed(u, 0)
        cnt[k] = 1
        reason[k] = -1
    code0 = _initial_code(x, u, P, qhead, qnext, qpts, qgeom, use_q, dim)
    if code0 >= 0:
        reason[0] = code0
        reason[1] = code0
        return
    live = np.ones(2, dtype=np.bool_)
    h = np.full(2, P[P_STEP])
    turn_limited = P[P_TURN_CHORD] > 0 and not P[P_ADAPTIVE] > 0
    if turn_limited:
        for k in range(2):
            h[k] = first_turn_step(
                V, G, T0, S0, T1, S1, x, u, un, k, 1.0 if k == 0 else -1.0, P, K, W, acc
            )
    length = np.zeros(2)
    steps = np.zeros(2, dtype=np.int64)
    armed = np.zeros(2, dtype=np.bool_)
    accepted = np.zeros(2, dtype=np.bool_)
    next_h = np.empty(2)
    seg = np.zeros(2)
    code = np.empty(2, dtype=np.int64)
    frac = np.empty(2)
    partner = np.zeros(2, dtype=np.bool_)
    loop_stop = np.zeros(2, dtype=np.bool_)
    loop_t = np.zeros(2)
    adaptive = P[P_ADAPTIVE] > 0
    tol = P[P_LOOP_TOL]
    max_steps = np.int64(P[P_MAX_STEPS])
    has_bounds = P[P_HAS_BOUNDS] > 0
    finite_length = np.isfinite(P[P_MAX_LENGTH])
    while live[0] or live[1]:
        for k in range(2):
            accepted[k] = False
            if not live[k]:
                continue
            sign = 1.0 if k == 0 else -1.0
            if adaptive:
                ok, nh = dopri5_head_step(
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
                    h[k],
                    sign,
                    a7,
                    e7,
                    exponent,
                    P[P_RTOL],
                    P[P_ATOL],
                    P[P_MAX_STEP],
                    dim,
                    K,
                    W,
                    acc,
                )
                accepted[k] = ok
                next_h[k] = nh
            else:
                rk4_head_step(V, G, T0, S0, T1, S1, x, u, xn, un, k, h[k], sign, b4, K, W, acc)
                accepted[k] = True
                next_h[k] = turn_limited_step(u, un, k, h[k], P) if turn_limited else h[k]
            if accepted[k]:
                for c in range(3):
                    pos[k, c] = xn[k, c]
        # Loop closure needs both heads' new positions first.
        for k in range(2):
            code[k] = -1
            frac[k] = np.inf if accepted[k] else 1.0
            partner[k] = False
            loop_stop[k] = False
            if not accepted[k]:
                continue
            s2 = 0.0
            for c in range(3):
                s2 += (xn[k, c] - x[k, c]) ** 2
            seg[k] = np.sqrt(s2)
            o = 1 - k
            was_armed = armed[k]
            gap2 = 0.0
            for c in range(3):
                gap2 += (xn[k, c] - pos[o, c]) ** 2
            # LoopClosure(within_step): the step's length where it is shorter than tol
            reach = min(tol, h[k]) if turn_limited else tol
            if gap2 > (2.0 * tol) ** 2 or length[k] + seg[k] > np.pi * reach:
                armed[k] = True
            if was_armed:
                sv2 = 0.0
                dot = 0.0
                for c in range(3):
                    sv = xn[k, c] - x[k, c]
                    sv2 += sv * sv
                    dot += (pos[o, c] - x[k, c]) * sv
                t = dot / sv2 if sv2 > 0 else 0.0
                t = min(max(t, 0.0), 1.0)
                miss2 = 0.0
                for c in range(3):
                    miss2 += (pos[o, c] - x[k, c] - t * (xn[k, c] - x[k, c])) ** 2
                loop_stop[k] = miss2 < reach * reach
                loop_t[k] = t
        for k in range(2):
            if not accepted[k]:
                continue
            best = np.inf
            c_best = -1
            bounds_won = False
            if has_bounds:
                f = _bounds_fraction(x, k, xn, k, P, dim)
                if f < best:
                    c_best, best, bounds_won = BOUNDS, f, True
            near_line = use_q and near(
                qhead, qnext, qpts, qgeom, xn[k, 0], xn[k, 1], P[P_PROXIMITY]
            )
            if near_line and best > 0.0:
                c_best, best, bounds_won = PROXIMITY, 0.0, False
            if loop_stop[k]:
                f = 1.0 if (loop_t[k] >= 1.0 and not loop_stop[1 - k]) else 0.0
                if f < best:
                    c_best, best, bounds_won = LOOP, f, False
            if finite_length and length[k] + seg[k] >= P[P_MAX_LENGTH]:
                f = (P[P_MAX_LENGTH] - length[k]) / seg[k] if seg[k] > 0 else 0.0
                f = min(max(f, 0.0), 1.0)
                if f < best:
                    c_best, best, bounds_won = MAX_LENGTH, f, False
            dot = u[k, 0] * un[k, 0] + u[k, 1] * un[k, 1] + u[k, 2] * un[k, 2]
            flip = not (dot >= 0) or not np.isfinite(seg[k])
            if _speed(un, k) < P[P_MIN_SPEED] or seg[k] < 0.5 * h[k] or flip:
                f = 0.0 if flip else 1.0
                if f < best:
                    c_best, best, bounds_won = STAGNATION, f, False
            if steps[k] + 1 >= max_steps and best > 1.0:
                c_best, best, bounds_won = MAX_STEPS, 1.0, False
            code[k] = c_best
            frac[k] = best
            partner[k] = c_best == LOOP
            if c_best >= 0 and CUT_EPS < best < 1.0:
                for c in range(3):
                    cut[k, c] = x[k, c] + best * (xn[k, c] - x[k, c])
                if bounds_won:
                    for c in range(dim):
                        cut[k, c] = min(max(cut[k, c], P[P_LO + c]), P[P_HI + c])
        for k in range(2):
            o = 1 - k
            if partner[k] and live[o] and code[o] < 0:
                code[o] = LOOP
                frac[o] = 1.0
        for k in range(2):
            if not live[k]:
                continue
            if adaptive and code[k] < 0 and next_h[k] < P[P_MIN_STEP]:
                code[k] = STAGNATION
            if accepted[k]:
                n = cnt[k]
                if code[k] < 0 or frac[k] >= 1.0:
                    for c in range(3):
                        hp[k, n, c] = xn[k, c]
                    hs[k, n] = _speed(un, k)
                    cnt[k] = n + 1
                elif frac[k] > CUT_EPS:
                    for c in range(3):
                        hp[k, n, c] = cut[k, c]
                    velocity_at(V, G, T0, S0, T1, S1, cut[k, 0], cut[k, 1], cut[k, 2], W, 1, acc)
                    hs[k, n] = _speed(W, 1)
                    cnt[k] = n + 1
                if code[k] >= 0:
                    for c in range(3):
                        pos[k, c] = hp[k, cnt[k] - 1, c]
            if code[k] >= 0:
                reason[k] = code[k]
                live[k] = False
                continue
            if accepted[k]:
                for c in range(3):
                    x[k, c] = xn[k, c]
                    u[k, c] = un[k, c]
                length[k] += seg[k]
                steps[k] += 1
            h[k] = next_h[k]


@njit(**OPTIONS)
def join_pair(hp, hs, cnt, reason, out_p, out_s, start):
    """Write the joined line (backward reversed, forward, closing vertex) at out[start:].

    Returns (vertex count, seed index, closed).
    """
    nf = cnt[0]
    nb = cnt[1]
    closed = reason[0] == LOOP or reason[1] == LOOP
    o = start
    for i in range(nb - 1, 0, -1):
        for c in range(3):
            out_p[o, c] = hp[1, i, c]
        out_s[o] = hs[1, i]
        o += 1
    for i in range(nf):
        for c in range(3):
            out_p[o, c] = hp[0, i, c]
        out_s[o] = hs[0, i]
        o += 1
    if closed:
        k, i = (1, nb - 1) if nb > 1 else (0, 0)
        for c in range(3):
            out_p[o, c] = hp[k, i, c]
        out_s[o] = hs[k, i]
        o += 1
    return o - start, nb - 1, closed


def _empty_q():
    """An empty vertex grid (no proximity test): head, next, points, geometry."""
    geom = np.array([0.0, 0.0, 1.0, 1.0, 1.0])
    return np.full(1, -1, dtype=np.int64), np.zeros(1, dtype=np.int64), np.zeros((1, 3)), geom


@njit(cache=True, error_model="numpy", nogil=True, parallel=True)
def _trace_all(
    V,
    G,
    T0,
    S0,
    T1,
    S1,
    seeds,
    P,
    b4,
    a7,
    e7,
    exponent,
    qhead,
    qnext,
    qpts,
    qgeom,
    hp,
    hs,
    cnt,
    reason,
):
    for s in prange(seeds.shape[0]):
        trace_pair(
            V,
            G,
            T0,
            S0,
            T1,
            S1,
            seeds[s],
            P,
            b4,
            a7,
            e7,
            exponent,
            qhead,
            qnext,
            qpts,
            qgeom,
            False,
            hp[s],
            hs[s],
            cnt[s],
            reason[s],
        )


@njit(**OPTIONS)
def _join_all(hp, hs, cnt, reason, out_p, out_s, offsets, seed_index, closed):
    o = 0
    for s in range(hp.shape[0]):
        n, si, cl = join_pair(hp[s], hs[s], cnt[s], reason[s], out_p, out_s, o)
        offsets[s] = o
        seed_index[s] = si
        closed[s] = cl
        o += n
    offsets[hp.shape[0]] = o


def trace_seeds(F, seeds, P, tables, cap):
    """Trace every seed (k, 3) through the field F (``FastField.data``).

    Returns the joined lines, flat: (points, speeds, offsets, seed_index, reasons, closed).
    """
    k = seeds.shape[0]
    hp = np.empty((k, 2, cap, 3))
    hs = np.empty((k, 2, cap))
    cnt = np.zeros((k, 2), dtype=np.int64)
    reason = np.full((k, 2), -1, dtype=np.int64)
    _trace_all(*F, seeds, P, *tables, *_empty_q(), hp, hs, cnt, reason)
    total = int(cnt.sum()) + k
    out_p = np.empty((total, 3))
    out_s = np.empty(total)
    offsets = np.zeros(k + 1, dtype=np.int64)
    seed_index = np.zeros(k, dtype=np.int64)
    closed = np.zeros(k, dtype=np.bool_)
    _join_all(hp, hs, cnt, reason, out_p, out_s, offsets, seed_index, closed)
    return out_p[: offsets[k]], out_s[: offsets[k]], offsets, seed_index, reason, closed
