"""Evenly spaced 2D lines in numba: the compiled ``evenly_spaced.evenly_spaced_lines``.

The rules are the reference's (``evenly_spaced.py``): seeds from a queue, one candidate at a
time traced by ``_compiled_kernels.trace_pair`` with proximity to a grid of the accepted
vertices in cells of ``d_test``, a line of at least 2 vertices accepted, its side seeds
appended to the queue.  ``evenly_spaced_run`` takes seeds until a given number of lines is
accepted, so :func:`evenly_spaced_fast` yields batches and polls for cancellation in
between; it returns early (``RUN_GROW``) when a buffer might overflow, and the driver grows
the buffers and calls again.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
from numba import njit

from jetsolve.trace._compiled import TABLES, check_field, line_of, param_array, read_only
from jetsolve.trace._compiled_field import FastField
from jetsolve.trace._compiled_kernels import insert, join_pair, near, trace_pair
from jetsolve.trace._compiled_steps import OPTIONS, P_HI, P_LO
from jetsolve.trace.evenly_spaced import EVENLY_SPACED_BATCH, side_seed_stride, tracing_params
from jetsolve.trace.integrate import Streamline, TraceCancelled, TraceParams

__all__ = ["evenly_spaced_fast"]

# Layout of the run's state array.
# (S_TRACED, S_TRACED_VERTICES: candidates traced and their vertices, accepted or not; diagnostics.)
S_QUEUE_READ, S_QUEUE_LEN, S_LINES, S_POINTS, S_TRACED, S_TRACED_VERTICES = range(6)
S_SIZE = 6
#: evenly_spaced_run's answers: the target was reached or the queue is empty; or a buffer is full.
RUN_DONE, RUN_GROW = 0, 1


@njit(**OPTIONS)
def _side_seeds(pts, start, n, d_sep, stride, queue, q_len):
    """Push the seeds d_sep off both sides of every stride-th vertex; returns the queue's length.

    ``evenly_spaced.side_seeds`` for the line ``pts[start:start + n]``.
    """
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


@njit(**OPTIONS)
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
        if not inside or near(qhead, qnext, pts, qgeom, seed[0], seed[1], d_sep):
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
            insert(qhead, qnext, pts, qgeom, p)
        S[S_POINTS] = start + n
        S[S_LINES] = line + 1
        S[S_QUEUE_LEN] = _side_seeds(pts, start, n, d_sep, stride, queue, S[S_QUEUE_LEN])
    return RUN_DONE


def evenly_spaced_fast(
    field: FastField,
    params: TraceParams,
    d_sep: float,
    d_test: float,
    first_seeds: np.ndarray,
    max_lines: int,
    should_stop: Callable[[], bool] | None = None,
    batch_lines: int = EVENLY_SPACED_BATCH,
) -> Iterator[list[Streamline]]:
    """Evenly spaced lines in batches of ``batch_lines`` (as ``evenly_spaced_lines``).

    ``first_seeds`` (k, 2) is the queue's start (initial seeds, then the coarse grid).

    Raises
    ------
    TraceCancelled
        When ``should_stop()`` returned True between batches.
    """
    check_field(field, 2)
    P = param_array(tracing_params(params, d_test), proximity=d_test)
    lo = np.asarray(params.bounds_min, dtype=float)
    hi = np.asarray(params.bounds_max, dtype=float)
    stride = side_seed_stride(d_sep, params.step)
    cap = params.max_steps + 2
    hp = np.empty((2, cap, 3))
    hs = np.empty((2, cap))

    # Vertex lists in cells of side d_test: a step's proximity test reads 3 x 3 cells, a seed's
    # 5 x 5 (evenly_spaced.OccupancyGrid).
    n_cells = np.maximum(1, np.ceil((hi - lo) / d_test)).astype(np.int64)
    head = np.full(int(np.prod(n_cells)), -1, dtype=np.int64)
    geom = np.array([lo[0], lo[1], 1.0 / d_test, n_cells[0], n_cells[1]], dtype=float)
    state = np.zeros(S_SIZE, dtype=np.int64)
    # Buffers sized for the lines that fill the box (area / (d_sep step) vertices, 1.5 times
    # over): growing them copies, and np.empty costs nothing for pages never written.
    filled = 1.5 * float(np.prod(hi - lo)) / (d_sep * params.step)
    vertices = int(min(filled, max_lines * (2 * cap + 1))) + 8 * cap + 4096
    queue = np.zeros((first_seeds.shape[0] + 2 * (vertices // stride + 1), 3))
    queue[: first_seeds.shape[0], :2] = first_seeds
    state[S_QUEUE_LEN] = first_seeds.shape[0]
    pts = np.empty((vertices, 3))
    spd = np.empty(pts.shape[0])
    nxt = np.empty(pts.shape[0], dtype=np.int64)
    offsets = np.zeros(min(max_lines, 1024) + 1, dtype=np.int64)
    meta = np.zeros((offsets.shape[0] - 1, 4), dtype=np.int64)

    done = 0
    while done < max_lines:
        if should_stop is not None and should_stop():
            raise TraceCancelled("evenly spaced streamlines cancelled")
        target = min(max_lines, done + batch_lines)
        while True:
            status = evenly_spaced_run(
                *field.data,
                P,
                *TABLES,
                float(d_sep),
                stride,
                queue,
                state,
                pts,
                spd,
                offsets,
                meta,
                head,
                nxt,
                geom,
                hp,
                hs,
                target,
            )
            if status == RUN_DONE:
                break
            worst = 2 * cap + 1
            if state[S_POINTS] + worst > pts.shape[0]:
                pts, spd, nxt = _grow(pts), _grow(spd), _grow(nxt)
            if state[S_QUEUE_LEN] + 2 * (worst // stride + 1) > queue.shape[0]:
                queue = _grow(queue)
            if state[S_LINES] + 1 >= offsets.shape[0]:
                offsets, meta = _grow(offsets), _grow(meta)
        n = int(state[S_LINES])
        if n == done:
            return
        batch = []
        first = offsets[done]
        # one copy for the batch, each line a read-only view of it (its seed is its vertex)
        block_p = read_only(pts[first : offsets[n], :2].copy())
        block_s = read_only(spd[first : offsets[n]].copy())
        bounds = (offsets[done : n + 1] - first).tolist()
        for j, (si, forward, backward, closed) in enumerate(meta[done:n].tolist()):
            a, b = bounds[j], bounds[j + 1]
            batch.append(
                line_of(
                    block_p[a:b], block_s[a:b], block_p[a + si], si, (forward, backward), closed
                )
            )
        done = n
        yield batch
        if state[S_QUEUE_READ] >= state[S_QUEUE_LEN]:
            return


def _grow(arr: np.ndarray) -> np.ndarray:
    """Twice the rows, the old ones copied (the kernels write every row before reading it)."""
    out = np.empty((arr.shape[0] * 2,) + arr.shape[1:], dtype=arr.dtype)
    out[: arr.shape[0]] = arr
    return out
