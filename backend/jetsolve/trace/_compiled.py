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

from collections.abc import Callable

import numba
import numpy as np

from jetsolve.field._pair_sums import _CALL_LOCK
from jetsolve.trace import _compiled_steps as K
from jetsolve.trace._compiled_field import FastField
from jetsolve.trace._compiled_kernels import trace_seeds
from jetsolve.trace.butcher import DOPRI5, RK4
from jetsolve.trace.integrate import MIN_STEP_RATIO, Streamline, TraceCancelled, TraceParams
from jetsolve.trace.steppers import TURN_MAX_GROWTH, TURN_MIN_STEP_RATIO, turn_chord
from jetsolve.trace.termination import REASONS

__all__ = [
    "TABLES",
    "check_field",
    "line_of",
    "param_array",
    "read_only",
    "trace_fast",
]

#: Budget of the per-seed vertex buffers of one compiled call (bytes); bounds the seeds per chunk.
CHUNK_BYTES = 32 << 20
MAX_CHUNK = 256

TABLES = (
    np.ascontiguousarray(RK4.b),
    np.ascontiguousarray(DOPRI5.a),
    np.ascontiguousarray(DOPRI5.e),
    1.0 / (DOPRI5.error_order + 1),
)


def param_array(params: TraceParams, proximity: float = 0.0) -> np.ndarray:
    """TraceParams as the kernels' float array (layout ``_compiled_steps.P_*``)."""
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


def read_only(arr: np.ndarray) -> np.ndarray:
    """``arr`` made read-only; every view of it is then read-only too (one call for all lines)."""
    arr.setflags(write=False)
    return arr


def line_of(points, speeds, seed, seed_index, reasons, closed) -> Streamline:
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
    pts = read_only(np.ascontiguousarray(points[:, :d]))
    spd = read_only(np.ascontiguousarray(speeds))
    seeds = read_only(np.array(seeds, dtype=float))
    bounds = offsets.tolist()
    return [
        line_of(
            pts[bounds[k] : bounds[k + 1]], spd[bounds[k] : bounds[k + 1]], seeds[k], si, codes, cl
        )
        for k, (si, codes, cl) in enumerate(
            zip(seed_index.tolist(), reasons.tolist(), closed.tolist())
        )
    ]


def check_field(field: FastField, d: int) -> None:
    if field.dim != d:
        raise ValueError(f"the field has dimension {field.dim} but the seeds have dimension {d}")


def _trace_balanced(data, seeds, P, cap):
    """``trace_seeds`` with the seeds handed to the threads one at a time.

    Lines differ in length by orders of magnitude (stagnation at the seed, max length),
    and numba's default split gives each thread an equal share of seeds: the call then
    waits for the thread with the longest lines (more so on a loaded machine).
    """
    previous = numba.set_parallel_chunksize(1)
    try:
        return trace_seeds(data, seeds, P, TABLES, cap)
    finally:
        numba.set_parallel_chunksize(previous)


def trace_fast(
    field: FastField,
    seeds: np.ndarray,
    params: TraceParams,
    should_stop: Callable[[], bool] | None = None,
) -> list[Streamline]:
    """Lines through every seed (k, d), as ``streamlines.trace_streamlines`` (seeds checked).

    Raises
    ------
    TraceCancelled
        When ``should_stop()`` returned True before a chunk of seeds.
    """
    k, d = seeds.shape
    check_field(field, d)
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
