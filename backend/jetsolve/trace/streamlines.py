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
as the velocity, and chooses the implementation by it: a FastField is traced by the
compiled code (``_compiled.py``, ``_compiled_evenly_spaced.py``), with the same rules in
the same arithmetic order and no Python per step; a plain callable (``field.velocity``,
``fast_field.__call__`` or anything else) runs the numpy reference (``integrate.py``,
``evenly_spaced.py``).  On the same field both give the same lines.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

from jetsolve.trace._compiled import trace_fast
from jetsolve.trace._compiled_evenly_spaced import evenly_spaced_fast
from jetsolve.trace._compiled_field import FastField
from jetsolve.trace.evenly_spaced import check_arguments, evenly_spaced_lines, first_seeds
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
    """Evenly spaced 2D streamlines (Jobard-Lefer), yielded in batches as they are accepted.

    Same parameters as :func:`evenly_spaced_2d`.  Once ``should_stop()`` returns
    True the iterator ends without yielding the unfinished batch.

    Yields
    ------
    list of Streamline
        The next ``evenly_spaced.EVENLY_SPACED_BATCH`` lines (fewer in the last batch), in
        acceptance order: the first lines are the longest-range ones, later ones fill the gaps.
    """
    return _quiet(
        _evenly_spaced(
            velocity, params, d_sep, d_test_ratio, seed, max_lines, initial_seeds, should_stop
        )
    )


def _evenly_spaced(velocity, params, d_sep, d_test_ratio, seed, max_lines, initial_seeds, stop):
    """The batches of evenly spaced lines: compiled on a FastField, the reference otherwise.

    The arguments are checked now, not at the first batch.
    """
    d_test, max_lines, initial = check_arguments(
        params, d_sep, d_test_ratio, max_lines, initial_seeds
    )
    queue = first_seeds(params, float(d_sep), seed, initial)
    run = evenly_spaced_fast if isinstance(velocity, FastField) else evenly_spaced_lines
    return run(velocity, params, float(d_sep), d_test, queue, max_lines, stop)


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
        Randomness of the coarse grid of first seeds: their jitter and their order.
    max_lines : int
        Stop after this many lines.
    initial_seeds : array_like, shape (k, 2), optional
        Seeds tried first, in order (e.g. at the particles).
    should_stop : callable, optional
        Polled between batches of lines (and between chunks of steps by the
        reference); True raises :class:`TraceCancelled`.

    Returns
    -------
    list of Streamline
        In acceptance order (the rules: ``evenly_spaced.py``).  Every step of a line
        ends at least ``d_test`` from the vertices of the lines accepted before it.

    Raises
    ------
    ValueError
        Invalid parameters (named in the message).
    TraceCancelled
        When ``should_stop()`` returned True.
    """
    lines: list[Streamline] = []
    for batch in _evenly_spaced(
        velocity, params, d_sep, d_test_ratio, seed, max_lines, initial_seeds, should_stop
    ):
        lines.extend(batch)
    return lines
