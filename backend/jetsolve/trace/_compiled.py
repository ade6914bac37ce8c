"""Compiled streamline tracing: the fast path behind ``streamlines.py`` for a FastField.

``trace_fast`` and ``evenly_spaced_fast`` give the same lines as the reference
(``integrate.trace_heads``, ``evenly_spaced.evenly_spaced_lines``) on the same field, with
no Python per step: the stepping, the termination events and both directions of every seed
run in numba (``_compiled_kernels.py``) on a field of ``_compiled_field.py`` (exact
cell-list sums or an interpolated grid).

The one difference from the reference: cancellation is polled between chunks of seeds
(``trace_fast``) or between batches of accepted lines (``evenly_spaced_fast``), never
inside a chunk.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numba
import numpy as np

from jetsolve.field._pair_sums import _CALL_LOCK
from jetsolve.trace import _compiled_kernels as K
from jetsolve.trace._compiled_field import FastField
from jetsolve.trace.butcher import DOPRI5, RK4
from jetsolve.trace.evenly_spaced import EVENLY_SPACED_BATCH, side_seed_stride, tracing_params
from jetsolve.trace.integrate import (
    MIN_STEP_RATIO,
    TURN_MAX_GROWTH,
    TURN_MIN_STEP_RATIO,
    Streamline,
    TraceCancelled,
    TraceParams,
    turn_chord,
)
from jetsolve.trace.termination import REASONS

__all__ = ["FastField", "trace_fast", "evenly_spaced_fast", "param_array"]

#: Budget of the per-seed vertex buffers of one compiled call (bytes); bounds the seeds per chunk.
CHUNK_BYTES = 32 << 20
MAX_CHUNK = 256

_TABLES = (
    np.ascontiguousarray(RK4.b),
    np.ascontiguousarray(DOPRI5.a),
    np.ascontiguousarray(DOPRI5.e),
    1.0 / (DOPRI5.error_order + 1),
)


def param_array(params: TraceParams, proximity: float = 0.0) -> np.ndarray:
    """TraceParams as the kernels' float array (layout ``fast_trace_kernels.P_*``)."""
    P = np.zeros(K.P_SIZE)
    P[K.P_STEP] = params.step
    P[K.P_RTOL] = params.rtol
    P[K.P_ATOL] = params.atol
    P[K.P_MAX_LENGTH] = params.max_length
    P[K.P_MIN_SPEED] = params.min_speed
    P[K.P_LOOP_TOL] = params.resolved_loop_tolerance
    P[K.P_MAX_STEP] = params.resolved_max_step
    P[K.P_MIN_STEP] = MIN_STEP_RATIO * params.step
    if params.bounds_min is not None:
        d = len(params.bounds_min)
        P[K.P_LO : K.P_LO + d] = params.bounds_min
        P[K.P_HI : K.P_HI + d] = params.bounds_max
        P[K.P_HAS_BOUNDS] = 1.0
    P[K.P_ADAPTIVE] = 1.0 if params.method == "dopri5" else 0.0
    P[K.P_MAX_STEPS] = params.max_steps
    P[K.P_PROXIMITY] = proximity
    if params.max_turn is not None:
        P[K.P_TURN_CHORD] = turn_chord(params.max_turn)
        P[K.P_TURN_MIN_STEP] = TURN_MIN_STEP_RATIO * params.step
        P[K.P_TURN_MAX_GROWTH] = TURN_MAX_GROWTH
    return P


def _padded(points, d) -> np.ndarray:
    out = np.zeros((points.shape[0], 3))
    out[:, :d] = points
    return out


def _read_only(arr: np.ndarray) -> np.ndarray:
    """``arr`` made read-only; every view of it is then read-only too (one call for all lines)."""
    arr.setflags(write=False)
    return arr


def _line(points, speeds, seed, seed_index, reasons, closed) -> Streamline:
    """A Streamline of read-only arrays; ``reasons`` are the two stop codes as ints."""
    return Streamline(
        points=points,
        speeds=speeds,
        seed=seed,
        seed_index=seed_index,
        stop_forward=REASONS[reasons[0]],
        stop_backward=REASONS[reasons[1]],
        closed=bool(closed),
    )


def _lines(points, speeds, offsets, seed_index, reasons, closed, seeds, d) -> list[Streamline]:
    pts = _read_only(np.ascontiguousarray(points[:, :d]))
    spd = _read_only(np.ascontiguousarray(speeds))
    seeds = _read_only(np.array(seeds, dtype=float))
    bounds = offsets.tolist()
    return [
        _line(
            pts[bounds[k] : bounds[k + 1]], spd[bounds[k] : bounds[k + 1]], seeds[k], si, codes, cl
        )
        for k, (si, codes, cl) in enumerate(
            zip(seed_index.tolist(), reasons.tolist(), closed.tolist())
        )
    ]


def _check_field(field: FastField, d: int) -> None:
    if field.dim != d:
        raise ValueError(f"the field has dimension {field.dim} but the seeds have dimension {d}")


def _trace_balanced(data, seeds, P, cap):
    """``K.trace_seeds`` with the seeds handed to the threads one at a time.

    Lines differ in length by orders of magnitude (stagnation at the seed, max length),
    and numba's default split gives each thread an equal share of seeds: the call then
    waits for the thread with the longest lines (more so on a loaded machine).
    """
    previous = numba.set_parallel_chunksize(1)
    try:
        return K.trace_seeds(data, seeds, P, _TABLES, cap)
    finally:
        numba.set_parallel_chunksize(previous)


def trace_fast(
    field: FastField,
    seeds: np.ndarray,
    params: TraceParams,
    should_stop: Callable[[], bool] | None = None,
) -> list[Streamline]:
    """Lines through every seed (k, d), as ``streamlines.trace_streamlines`` (seeds already checked).

    Raises
    ------
    TraceCancelled
        When ``should_stop()`` returned True before a chunk of seeds.
    """
    k, d = seeds.shape
    _check_field(field, d)
    cap = params.max_steps + 2
    chunk = int(max(1, min(MAX_CHUNK, CHUNK_BYTES // (64 * cap))))
    P = param_array(params)
    lines: list[Streamline] = []
    for start in range(0, k, chunk):
        if should_stop is not None and should_stop():
            raise TraceCancelled("streamline integration cancelled")
        part = seeds[start : start + chunk]
        with _CALL_LOCK:
            flat = _trace_balanced(field.data, _padded(part, d), P, cap)
        lines.extend(_lines(*flat, part, d))
    return lines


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
    """Jobard-Lefer lines in batches of ``batch_lines`` (arguments checked by ``seeding``).

    ``first_seeds`` (k, 2) is the queue's start (initial seeds, then the coarse grid).

    Raises
    ------
    TraceCancelled
        When ``should_stop()`` returned True between batches.
    """
    _check_field(field, 2)
    P = param_array(tracing_params(params, d_test), proximity=d_test)
    lo = np.asarray(params.bounds_min, dtype=float)
    hi = np.asarray(params.bounds_max, dtype=float)
    stride = side_seed_stride(d_sep, params.step)
    cap = params.max_steps + 2
    hp = np.empty((2, cap, 3))
    hs = np.empty((2, cap))

    # Vertex lists in cells of side d_test: a step's proximity test reads 3 x 3 cells, a seed's 5 x 5.
    n_cells = np.maximum(1, np.ceil((hi - lo) / d_test)).astype(np.int64)
    head = np.full(int(np.prod(n_cells)), -1, dtype=np.int64)
    geom = np.array([lo[0], lo[1], 1.0 / d_test, n_cells[0], n_cells[1]], dtype=float)
    state = np.zeros(K.S_SIZE, dtype=np.int64)
    # Buffers sized for the lines that fill the box (area / (d_sep step) vertices, 1.5 times
    # over): growing them copies, and np.empty costs nothing for pages never written.
    filled = 1.5 * float(np.prod(hi - lo)) / (d_sep * params.step)
    vertices = int(min(filled, max_lines * (2 * cap + 1))) + 8 * cap + 4096
    queue = np.zeros((first_seeds.shape[0] + 2 * (vertices // stride + 1), 3))
    queue[: first_seeds.shape[0], :2] = first_seeds
    state[K.S_QUEUE_LEN] = first_seeds.shape[0]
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
            status = K.evenly_spaced_run(
                *field.data,
                P,
                *_TABLES,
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
            if status == K.RUN_DONE:
                break
            worst = 2 * cap + 1
            if state[K.S_POINTS] + worst > pts.shape[0]:
                pts, spd, nxt = _grow(pts), _grow(spd), _grow(nxt)
            if state[K.S_QUEUE_LEN] + 2 * (worst // stride + 1) > queue.shape[0]:
                queue = _grow(queue)
            if state[K.S_LINES] + 1 >= offsets.shape[0]:
                offsets, meta = _grow(offsets), _grow(meta)
        n = int(state[K.S_LINES])
        if n == done:
            return
        batch = []
        first = offsets[done]
        # one copy for the batch, each line a read-only view of it (its seed is its vertex)
        block_p = _read_only(pts[first : offsets[n], :2].copy())
        block_s = _read_only(spd[first : offsets[n]].copy())
        bounds = (offsets[done : n + 1] - first).tolist()
        for j, (si, forward, backward, closed) in enumerate(meta[done:n].tolist()):
            a, b = bounds[j], bounds[j + 1]
            batch.append(
                _line(block_p[a:b], block_s[a:b], block_p[a + si], si, (forward, backward), closed)
            )
        done = n
        yield batch
        if state[K.S_QUEUE_READ] >= state[K.S_QUEUE_LEN]:
            return


def _grow(arr: np.ndarray) -> np.ndarray:
    """Twice the rows, the old ones copied (the kernels write every row before reading it)."""
    out = np.empty((arr.shape[0] * 2,) + arr.shape[1:], dtype=arr.dtype)
    out[: arr.shape[0]] = arr
    return out
