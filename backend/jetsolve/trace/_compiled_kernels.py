"""Compiled (numba) streamline tracing: stepping, termination events, both directions of a seed.

The rules are those of the reference (``integrate.py`` and ``termination.py``),
transcribed per head instead of per array of heads:

- a seed is traced by two heads, forward and backward, advanced in lock step
  (one attempt each per iteration), because loop closure compares a head with
  its partner's position after the same iteration, as the reference does;
- after every accepted step the events are checked in the reference's order
  (bounds, proximity, loop, max length, stagnation, max steps); the smallest
  kept fraction wins, ties go to the event listed first; loop closure also
  stops the partner; a DOPRI5 step collapsing below ``min_step`` is stagnation;
- the kept fraction decides the last vertex exactly as in ``trace_heads``.
- turn-limited RK4 (``P_TURN_CHORD`` > 0): the first step from a probe half a step
  from the seed, every next one from the last step's turn, with the reference's
  arithmetic in the same order (sums component by component, no arccos), so both
  give the same lines to rounding.

No Python runs per step: a batch of seeds is one call (``trace_seeds``,
parallel over seeds), and evenly spaced 2D lines (``evenly_spaced_run``) trace
one candidate after another against a cell grid of the accepted vertices,
returning after a given number of lines so the caller can yield a batch and
poll for cancellation.  Every kernel uses IEEE division (``error_model="numpy"``):
a zero division gives inf or NaN, as numpy does in the reference.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from jetsolve.trace._compiled_field import velocity_at
from jetsolve.trace.termination import REASON_CODE

__all__ = [
    "P_LO",
    "P_HI",
    "P_SIZE",
    "S_SIZE",
    "BOUNDS",
    "STAGNATION",
    "MAX_STEPS",
    "MAX_LENGTH",
    "LOOP",
    "PROXIMITY",
    "SAFETY",
    "MIN_FACTOR",
    "MAX_FACTOR",
    "CUT_EPS",
]

# Layout of the float parameter array (see fast_trace.param_array).
P_STEP, P_RTOL, P_ATOL, P_MAX_LENGTH, P_MIN_SPEED, P_LOOP_TOL, P_MAX_STEP, P_MIN_STEP = range(8)
P_LO = 8  # 3 entries
P_HI = 11  # 3 entries
P_HAS_BOUNDS, P_ADAPTIVE, P_MAX_STEPS, P_PROXIMITY = 14, 15, 16, 17
# Turn-limited RK4 (integrate.turn_limited_steps): 0 in P_TURN_CHORD means fixed steps; the
# limit as a distance between unit vectors, the shortest step, the growth per step.
P_TURN_CHORD, P_TURN_MIN_STEP, P_TURN_MAX_GROWTH = 18, 19, 20
P_SIZE = 21

# Layout of the evenly spaced run's state array.
# (S_TRACED, S_TRACED_VERTICES: candidates traced and their vertices, accepted or not; diagnostics.)
S_QUEUE_READ, S_QUEUE_LEN, S_LINES, S_POINTS, S_TRACED, S_TRACED_VERTICES = range(6)
S_SIZE = 6
#: evenly_spaced_run's answers: the target was reached or the queue is empty; or a buffer is full.
RUN_DONE, RUN_GROW = 0, 1

BOUNDS = REASON_CODE["bounds"]
STAGNATION = REASON_CODE["stagnation"]
MAX_STEPS = REASON_CODE["max_steps"]
MAX_LENGTH = REASON_CODE["max_length"]
LOOP = REASON_CODE["loop"]
PROXIMITY = REASON_CODE["proximity"]

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
CUT_EPS = 1e-12
_TINY = float(np.finfo(float).tiny)


# nogil: a server thread tracing must not hold the event loop (sending batches, reading edits) up.
_opts = dict(cache=True, error_model="numpy", nogil=True)


@njit(**_opts)
def _direction(src, r, sign, K, i):
    """K[i] = sign src[r] / |src[r]| (|u| floored at the smallest normal float)."""
    speed = np.sqrt(src[r, 0] * src[r, 0] + src[r, 1] * src[r, 1] + src[r, 2] * src[r, 2])
    f = sign / max(speed, _TINY)
    K[i, 0] = src[r, 0] * f
    K[i, 1] = src[r, 1] * f
    K[i, 2] = src[r, 2] * f


@njit(**_opts)
def _rk4(V, G, T0, S0, T1, S1, x, u, xn, un, k, h, sign, b, K, W, acc):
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


@njit(**_opts)
def _turn_limited_step(u, un, k, h, P):
    """integrate.turn_limited_steps for head k: the step after one of length h from u[k] to un[k]."""
    fu = 1.0 / max(np.sqrt(u[k, 0] * u[k, 0] + u[k, 1] * u[k, 1] + u[k, 2] * u[k, 2]), _TINY)
    fn = 1.0 / max(np.sqrt(un[k, 0] * un[k, 0] + un[k, 1] * un[k, 1] + un[k, 2] * un[k, 2]), _TINY)
    sq = 0.0
    for c in range(3):
        d = u[k, c] * fu - un[k, c] * fn
        sq = d * d if c == 0 else sq + d * d
    factor = SAFETY * P[P_TURN_CHORD] / np.sqrt(sq)
    factor = 1.0 if np.isnan(factor) else min(factor, P[P_TURN_MAX_GROWTH])
    return min(max(h * factor, P[P_TURN_MIN_STEP]), P[P_STEP])


@njit(**_opts)
def _first_turn_step(V, G, T0, S0, T1, S1, x, u, un, k, sign, P, K, W, acc):
    """integrate.first_turn_steps for head k (un[k] is scratch)."""
    step = P[P_STEP]
    _direction(u, k, sign, K, 0)
    for c in range(3):
        W[0, c] = x[k, c] + 0.5 * step * K[0, c]
    velocity_at(V, G, T0, S0, T1, S1, W[0, 0], W[0, 1], W[0, 2], un, k, acc)
    return _turn_limited_step(u, un, k, 0.5 * step, P)


@njit(**_opts)
def _dopri5(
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
    """One attempt of head k; returns (accepted, next step).  xn[k], un[k]: the new point and u there."""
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


@njit(**_opts)
def _cell_index(v, origin, inv, n):
    c = np.int64(np.floor((v - origin) * inv)) if np.isfinite(v) else 0
    return min(max(c, 0), n - 1)


@njit(**_opts)
def _near(head, nxt, pts, geom, x0, x1, radius):
    """True when an accepted vertex lies closer than radius to (x0, x1).

    geom = (origin x, origin y, 1 / cell, cells x, cells y) of the grid of vertex lists.
    """
    n0 = np.int64(geom[3])
    n1 = np.int64(geom[4])
    cx = _cell_index(x0, geom[0], geom[2], n0)
    cy = _cell_index(x1, geom[1], geom[2], n1)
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


@njit(**_opts)
def _insert(head, nxt, pts, geom, p):
    """Put vertex p into the list of its cell."""
    n1 = np.int64(geom[4])
    cx = _cell_index(pts[p, 0], geom[0], geom[2], np.int64(geom[3]))
    cy = _cell_index(pts[p, 1], geom[1], geom[2], n1)
    c = cx * n1 + cy
    nxt[p] = head[c]
    head[c] = p


@njit(**_opts)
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


@njit(**_opts)
def _speed(u, r):
    return np.sqrt(u[r, 0] * u[r, 0] + u[r, 1] * u[r, 1] + u[r, 2] * u[r, 2])


@njit(**_opts)
def _initial_code(x, u, P, qhead, qnext, qpts, qgeom, use_q, dim):
    """Event of a seed itself (a zero-length step: x[0] is the seed, u[0] the velocity there), or -1."""
    code = -1
    best = np.inf
    if P[P_HAS_BOUNDS] > 0:
        f = _bounds_fraction(x, 0, x, 0, P, dim)
        if f < best:
            code, best = BOUNDS, f
    if use_q and _near(qhead, qnext, qpts, qgeom, x[0, 0], x[0, 1], P[P_PROXIMITY]):
        if best > 0.0:
            code, best = PROXIMITY, 0.0
    flip = not (u[0, 0] * u[0, 0] + u[0, 1] * u[0, 1] + u[0, 2] * u[0, 2] >= 0)
    if _speed(u, 0) < P[P_MIN_SPEED] or flip:
        f = 0.0 if flip else 1.0
        if f < best:
            code, best = STAGNATION, f
    return code


@njit(**_opts)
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
            h[k] = _first_turn_step(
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
                ok, nh = _dopri5(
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
                _rk4(V, G, T0, S0, T1, S1, x, u, xn, un, k, h[k], sign, b4, K, W, acc)
                accepted[k] = True
                next_h[k] = _turn_limited_step(u, un, k, h[k], P) if turn_limited else h[k]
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
            if use_q and _near(qhead, qnext, qpts, qgeom, xn[k, 0], xn[k, 1], P[P_PROXIMITY]):
                if best > 0.0:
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
            if steps[k] + 1 >= max_steps:
                if best > 1.0:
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


@njit(**_opts)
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


@njit(**_opts)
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
    """F: FastField.data."""
    """Trace every seed (k, 3); returns flat joined lines (points, speeds, offsets, seed_index, reasons, closed)."""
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


@njit(**_opts)
def _side_seeds(pts, start, n, d_sep, stride, queue, q_len):
    """Push the Jobard-Lefer seeds d_sep off both sides of every stride-th vertex; returns the new length."""
    for i in range(0, n, stride):
        p = start + i
        if i == 0:
            tx = pts[p + 1, 0] - pts[p, 0]
            ty = pts[p + 1, 1] - pts[p, 1]
        elif i == n - 1:
            tx = pts[p, 0] - pts[p - 1, 0]
            ty = pts[p, 1] - pts[p - 1, 1]
        else:
            tx = 0.5 * (pts[p + 1, 0] - pts[p - 1, 0])
            ty = 0.5 * (pts[p + 1, 1] - pts[p - 1, 1])
        norm = np.sqrt(tx * tx + ty * ty)
        if not norm > 0:
            continue
        nx = -ty / norm
        ny = tx / norm
        queue[q_len, 0] = pts[p, 0] + d_sep * nx
        queue[q_len, 1] = pts[p, 1] + d_sep * ny
        queue[q_len, 2] = 0.0
        queue[q_len + 1, 0] = pts[p, 0] - d_sep * nx
        queue[q_len + 1, 1] = pts[p, 1] - d_sep * ny
        queue[q_len + 1, 2] = 0.0
        q_len += 2
    return q_len


@njit(**_opts)
def evenly_spaced_run(
    V,
    G,
    T0,
    S0,
    T1,
    S1,
    P,
    b4,
    a7,
    e7,
    exponent,
    d_sep,
    stride,
    queue,
    S,
    pts,
    spd,
    offsets,
    meta,
    qhead,
    qnext,
    qgeom,
    hp,
    hs,
    target,
):
    """Jobard-Lefer: take seeds from the queue until ``target`` lines are accepted or it is empty.

    A seed is valid inside the box and at least d_sep from every accepted vertex; its
    line is traced with proximity d_test (P[P_PROXIMITY]) to the accepted vertices and
    accepted with at least 2 vertices, then its vertices join the vertex grid and its side
    seeds the queue.  meta[l] = (seed index, forward reason, backward reason, closed).
    Returns RUN_GROW (before taking a seed) when a buffer could overflow.
    """
    cnt = np.zeros(2, dtype=np.int64)
    reason = np.zeros(2, dtype=np.int64)
    cap = hp.shape[1]
    worst = 2 * cap + 1
    while S[S_LINES] < target and S[S_QUEUE_READ] < S[S_QUEUE_LEN]:
        if (
            S[S_POINTS] + worst > pts.shape[0]
            or S[S_LINES] + 1 >= offsets.shape[0]
            or S[S_QUEUE_LEN] + 2 * (worst // stride + 1) > queue.shape[0]
        ):
            return RUN_GROW
        seed = queue[S[S_QUEUE_READ]]
        S[S_QUEUE_READ] += 1
        inside = True
        for a in range(2):
            if not (P[P_LO + a] <= seed[a] <= P[P_HI + a]):
                inside = False
        if not inside or _near(qhead, qnext, pts, qgeom, seed[0], seed[1], d_sep):
            continue
        trace_pair(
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
            pts,
            qgeom,
            True,
            hp,
            hs,
            cnt,
            reason,
        )
        start = S[S_POINTS]
        n, si, closed = join_pair(hp, hs, cnt, reason, pts, spd, start)
        S[S_TRACED] += 1
        S[S_TRACED_VERTICES] += n
        if n < 2:
            continue
        line = S[S_LINES]
        offsets[line + 1] = start + n
        meta[line, 0] = si
        meta[line, 1] = reason[0]
        meta[line, 2] = reason[1]
        meta[line, 3] = 1 if closed else 0
        for p in range(start, start + n):
            _insert(qhead, qnext, pts, qgeom, p)
        S[S_POINTS] = start + n
        S[S_LINES] = line + 1
        S[S_QUEUE_LEN] = _side_seeds(pts, start, n, d_sep, stride, queue, S[S_QUEUE_LEN])
    return RUN_DONE
