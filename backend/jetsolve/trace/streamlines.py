"""Public entry points for streamlines: trace from seeds, in batches, or evenly spaced in 2D.

Examples
--------
>>> import numpy as np
>>> from jetsolve.trace.streamlines import TraceParams, trace_streamlines
>>> rotation = lambda x: np.stack([-x[:, 1], x[:, 0]], axis=1)
>>> (line,) = trace_streamlines(rotation, [[1.0, 0.0]], TraceParams(step=0.05))
>>> line.closed, line.stop_forward
(True, 'loop')

Notes
-----
Integration is in arc length (``dx/ds = u/|u|``, see ``integrate.py``); the
velocity callable takes points of shape (m, d) and returns velocities of shape
(m, d), and is called once per Runge-Kutta stage with every active head.

Every function here also takes a :class:`~jetsolve.trace._compiled_field.FastField`
as the velocity: the lines are then traced by the compiled path
(``fast_trace.py``) with the same rules and no Python per step.  A plain
callable (``field.velocity``, ``fast_field.__call__`` or anything else) runs
the reference implementation.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

from jetsolve.trace._compiled import FastField, trace_fast
from jetsolve.trace.integrate import (
    Streamline,
    TraceCancelled,
    TraceParams,
    join_heads,
    standard_events,
    trace_heads,
)
from jetsolve.trace.seeding import (
    budget,
    curve_seeds,
    evenly_spaced_lines,
    grid_seeds_3d,
    particle_ring_seeds,
    plane_seeds,
)
from jetsolve.trace.termination import REASONS

__all__ = [
    "FastField",
    "REASONS",
    "Streamline",
    "TraceCancelled",
    "TraceParams",
    "trace_streamlines",
    "iter_streamline_batches",
    "evenly_spaced_2d",
    "iter_evenly_spaced_2d",
    "grid_seeds_3d",
    "plane_seeds",
    "particle_ring_seeds",
    "curve_seeds",
    "budget",
]

Velocity = Callable[[np.ndarray], np.ndarray]


def _check_seeds(seeds, params: TraceParams) -> np.ndarray:
    arr = np.asarray(seeds, dtype=float)
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise ValueError(f"seeds must have shape (m, 2) or (m, 3), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("seeds contains NaN or Inf")
    if params.dim is not None and params.dim != arr.shape[1]:
        raise ValueError(
            f"seeds have dimension {arr.shape[1]} but the bounds have dimension {params.dim}"
        )
    return arr


def _trace(
    velocity: Velocity, seeds: np.ndarray, params: TraceParams, should_stop
) -> list[Streamline]:
    k = seeds.shape[0]
    if k == 0:
        return []
    if isinstance(velocity, FastField):
        return trace_fast(velocity, seeds, params, should_stop)
    starts = np.repeat(seeds, 2, axis=0)
    signs = np.tile([1.0, -1.0], k)
    traces = trace_heads(
        velocity, starts, signs, params, standard_events(params, 2 * k), should_stop
    )
    return join_heads(traces, seeds)


def trace_streamlines(
    velocity: Velocity,
    seeds,
    params: TraceParams,
    should_stop: Callable[[], bool] | None = None,
) -> list[Streamline]:
    """Trace the streamline through every seed, forward and backward, all at once.

    Parameters
    ----------
    velocity : callable
        ``(m, d) -> (m, d)``.
    seeds : array_like, shape (k, d)
    params : TraceParams
    should_stop : callable, optional
        Polled between chunks of steps; returning True raises
        :class:`TraceCancelled`.

    Returns
    -------
    list of Streamline
        One per seed, in seed order.

    Raises
    ------
    ValueError
        When seeds have the wrong shape or a dimension other than the bounds'.
    TraceCancelled
        When ``should_stop()`` returned True.
    """
    if not isinstance(params, TraceParams):
        raise ValueError(f"params must be a TraceParams, got {type(params).__name__}")
    return _trace(velocity, _check_seeds(seeds, params), params, should_stop)


def iter_streamline_batches(
    velocity: Velocity,
    seeds,
    params: TraceParams,
    batch_size: int,
    should_stop: Callable[[], bool] | None = None,
) -> Iterator[list[Streamline]]:
    """Trace seeds in consecutive batches, yielding each batch's lines when ready.

    Parameters
    ----------
    velocity : callable
        ``(m, d) -> (m, d)``.
    seeds : array_like, shape (k, d)
        In priority order (see :func:`jetsolve.trace.seeding.budget`).
    params : TraceParams
    batch_size : int
        Seeds per batch (>= 1).
    should_stop : callable, optional
        Polled before each batch and between chunks of steps; once it returns
        True the iterator ends without yielding the unfinished batch.

    Yields
    ------
    list of Streamline
        The lines of ``seeds[i:i + batch_size]``, in seed order.
    """
    if not isinstance(params, TraceParams):
        raise ValueError(f"params must be a TraceParams, got {type(params).__name__}")
    if isinstance(batch_size, bool) or int(batch_size) != batch_size or batch_size < 1:
        raise ValueError(f"batch_size must be an integer >= 1, got {batch_size!r}")
    arr = _check_seeds(seeds, params)
    return _batches(velocity, arr, params, int(batch_size), should_stop)


def _batches(velocity, seeds, params, batch_size, should_stop):
    for start in range(0, seeds.shape[0], batch_size):
        if should_stop is not None and should_stop():
            return
        try:
            yield _trace(velocity, seeds[start : start + batch_size], params, should_stop)
        except TraceCancelled:
            return


def iter_evenly_spaced_2d(
    velocity: Velocity,
    params: TraceParams,
    d_sep: float,
    d_test_ratio: float = 0.5,
    seed: int | np.random.Generator | None = 0,
    max_lines: int = 1000,
    initial_seeds=None,
    should_stop: Callable[[], bool] | None = None,
) -> Iterator[list[Streamline]]:
    """Evenly spaced 2D streamlines (Jobard-Lefer), yielded one generation at a time.

    Same parameters as :func:`evenly_spaced_2d`.  Once ``should_stop()`` returns
    True the iterator ends without yielding the unfinished generation.

    Yields
    ------
    list of Streamline
        The lines accepted in each generation (the first holds the longest-range
        lines, later ones fill the gaps).
    """
    gen = evenly_spaced_lines(
        velocity, params, d_sep, d_test_ratio, seed, max_lines, initial_seeds, should_stop
    )
    return _quiet(gen)


def _quiet(gen):
    try:
        yield from gen
    except TraceCancelled:
        return


def evenly_spaced_2d(
    velocity: Velocity,
    params: TraceParams,
    d_sep: float,
    d_test_ratio: float = 0.5,
    seed: int | np.random.Generator | None = 0,
    max_lines: int = 1000,
    initial_seeds=None,
    should_stop: Callable[[], bool] | None = None,
) -> list[Streamline]:
    """Evenly spaced streamlines of a 2D field in the box of ``params``.

    Parameters
    ----------
    velocity : callable
        ``(m, 2) -> (m, 2)``.
    params : TraceParams
        Must have 2D bounds; ``params.step`` must not exceed ``d_test``.
    d_sep : float
        Separation of neighbouring lines (world units): a new line starts at
        least ``d_sep`` from every accepted one.
    d_test_ratio : float
        ``d_test = d_test_ratio * d_sep`` (in (0, 1]): a line stops when it comes
        closer than ``d_test`` to another.
    seed : int, numpy Generator or None
        Randomness of the first seeds' jitter and of the candidate order.
    max_lines : int
        Stop after this many lines.
    initial_seeds : array_like, shape (k, 2), optional
        Seeds tried first, in order (e.g. at the particles).
    should_stop : callable, optional
        Polled between chunks of steps; True raises :class:`TraceCancelled`.

    Returns
    -------
    list of Streamline
        In acceptance order.  Vertices of different lines are at least
        ``d_test`` apart.

    Raises
    ------
    ValueError
        Invalid parameters (named in the message).
    TraceCancelled
        When ``should_stop()`` returned True.
    """
    lines: list[Streamline] = []
    for batch in evenly_spaced_lines(
        velocity, params, d_sep, d_test_ratio, seed, max_lines, initial_seeds, should_stop
    ):
        lines.extend(batch)
    return lines
