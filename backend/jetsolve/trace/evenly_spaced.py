"""Evenly spaced 2D streamlines (Jobard-Lefer): the rules, and their readable reference.

B. Jobard and W. Lefer, "Creating evenly-spaced streamlines of arbitrary density",
Visualization in Scientific Computing 1997: a line starts at a seed at least ``d_sep`` from
every accepted line and stops where it comes closer than ``d_test`` to one; the next seeds lie
``d_sep`` off both sides of the accepted lines.

Both implementations run exactly these rules, one candidate at a time, so each line sees every
line accepted before it (:func:`evenly_spaced_lines` here, in Python on any velocity callable;
``_compiled_evenly_spaced.py`` in numba on a FastField; the public functions in
``streamlines.py`` choose):

1. the seeds form a queue: the caller's initial seeds, then a jittered grid of spacing
   ``COARSE_SPACING * d_sep`` in random order (:func:`first_seeds`), then, as each line is
   accepted, the seeds ``d_sep`` off both sides of every ``stride``-th vertex of that line
   (:func:`side_seeds`, :func:`side_seed_stride`);
2. a seed is skipped when it lies outside the box or an accepted vertex is closer than
   ``d_sep`` to it;
3. its line is traced forward and backward with the standard events and
   :class:`~jetsolve.trace.termination.Proximity` after the box test: a step ending closer
   than ``d_test`` to an accepted vertex is dropped and ends that direction.  DOPRI5 steps
   are capped at ``d_test`` (:func:`tracing_params`) so that no step jumps over a line;
4. a line of at least 2 vertices is accepted: its vertices join the
   :class:`OccupancyGrid` and its side seeds the queue; shorter ones are dropped;
5. lines are handed out in batches of ``EVENLY_SPACED_BATCH`` (cancellation is polled
   before each batch), until ``max_lines`` lines or the queue is empty.

So every seed lies at least ``d_sep``, and every step of a line ends at least ``d_test``,
from the vertices of the lines accepted before it (with a step h <= d_test the polylines stay
``sqrt(d_test^2 - h^2 / 4)`` apart; a step cut at the box ends on the segment between two such
points).  Distances are compared squared (``dx*dx + dy*dy < r*r``), as the compiled code
does, and the steps are those of ``integrate.py``, in the compiled code's arithmetic order:
on the same field both implementations take the same decisions and give the same lines.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Callable, Iterator

import numpy as np

from jetsolve.trace.integrate import (
    Streamline,
    TraceCancelled,
    TraceParams,
    join_heads,
    standard_events,
    trace_heads,
)
from jetsolve.trace.seeding import check_count, grid_seeds_3d, random_generator
from jetsolve.trace.termination import Proximity

__all__ = [
    "EVENLY_SPACED_BATCH",
    "OccupancyGrid",
    "check_arguments",
    "evenly_spaced_lines",
    "first_seeds",
    "side_seed_stride",
    "side_seeds",
    "tracing_params",
]

Velocity = Callable[[np.ndarray], np.ndarray]

#: Spacing of the coarse grid of first seeds, in units of d_sep.
COARSE_SPACING = 4.0
#: Lines accepted per batch (the caller polls cancellation between batches).
EVENLY_SPACED_BATCH = 64


def check_arguments(params, d_sep, d_test_ratio, max_lines, initial_seeds):
    """``(d_test, max_lines, initial seeds (k, 2))`` from the public arguments, or ValueError."""
    if not isinstance(params, TraceParams):
        raise ValueError(f"params must be a TraceParams, got {type(params).__name__}")
    if params.dim != 2:
        raise ValueError(
            "params must have 2D bounds (bounds_min, bounds_max) for evenly spaced lines"
        )
    if not (isinstance(d_sep, (int, float)) and math.isfinite(d_sep) and d_sep > 0):
        raise ValueError(f"d_sep must be a finite number > 0, got {d_sep!r}")
    if not (isinstance(d_test_ratio, (int, float)) and 0 < d_test_ratio <= 1):
        raise ValueError(f"d_test_ratio must be in (0, 1], got {d_test_ratio!r}")
    d_test = float(d_test_ratio) * float(d_sep)
    if params.step > d_test:
        raise ValueError(f"params.step must be <= d_test = {d_test:g}, got {params.step:g}")
    max_lines = check_count("max_lines", max_lines)
    if initial_seeds is None:
        seeds = np.zeros((0, 2))
    else:
        seeds = np.asarray(initial_seeds, dtype=float)
        if seeds.ndim != 2 or seeds.shape[1] != 2 or not np.all(np.isfinite(seeds)):
            raise ValueError(f"initial_seeds must be finite with shape (k, 2), got {seeds.shape}")
    return d_test, max_lines, seeds


def first_seeds(params: TraceParams, d_sep: float, seed, initial: np.ndarray) -> np.ndarray:
    """The queue's start: ``initial``, then a jittered grid of spacing COARSE_SPACING d_sep.

    The grid's cells are about ``COARSE_SPACING * d_sep`` wide (rounded to whole cells per
    axis), one seed anywhere in each, in an order drawn from ``seed`` (an int, a numpy
    Generator or None): long lines first spread over the whole box.
    """
    rng = random_generator(seed)
    lo = np.asarray(params.bounds_min)
    hi = np.asarray(params.bounds_max)
    spacing = COARSE_SPACING * d_sep
    n_cells = np.maximum(1, np.round((hi - lo) / spacing)).astype(int)
    grid = grid_seeds_3d(lo, hi, int(np.prod(n_cells)), rng, jitter=1.0)
    return np.concatenate([initial, grid[rng.permutation(grid.shape[0])]])


def tracing_params(params: TraceParams, d_test: float) -> TraceParams:
    """``params`` with DOPRI5 steps capped at ``d_test``, so that no step jumps over a line."""
    if params.method == "dopri5":
        return dataclasses.replace(params, max_step=min(params.resolved_max_step, d_test))
    return params


def side_seed_stride(d_sep: float, step: float) -> int:
    """Vertices between two pairs of side seeds: a pair at least every ``d_sep / 2`` of line.

    Rounded down (and at least 1), so that candidates stay dense when the step is coarse; a
    candidate costs one proximity query.
    """
    return max(1, int(0.5 * d_sep / step))


def side_seeds(points: np.ndarray, d_sep: float, stride: int) -> np.ndarray:
    """The seeds ``d_sep`` off both sides of every ``stride``-th vertex of a line (k >= 2, 2).

    The tangent at a vertex is the central difference (one-sided at the ends); vertices with a
    zero tangent give no seeds.  Shape (2 m, 2): left then right of each vertex, in order.
    """
    tangent = np.empty_like(points)
    tangent[0] = points[1] - points[0]
    tangent[-1] = points[-1] - points[-2]
    tangent[1:-1] = 0.5 * (points[2:] - points[:-2])
    tangent = tangent[::stride]
    base = points[::stride]
    norm = np.sqrt(tangent[:, 0] * tangent[:, 0] + tangent[:, 1] * tangent[:, 1])
    ok = norm > 0
    normal = np.stack([-tangent[ok, 1] / norm[ok], tangent[ok, 0] / norm[ok]], axis=1)
    pairs = np.stack([base[ok] + d_sep * normal, base[ok] - d_sep * normal], axis=1)
    return pairs.reshape(-1, 2)


class OccupancyGrid:
    """The vertices of the accepted lines, binned in square cells over the box.

    Parameters
    ----------
    bounds_min, bounds_max : array_like, shape (2,)
        The box of the lines.
    cell : float
        Side of the cells (``d_test``: a step's test reads 3 x 3 cells).

    Notes
    -----
    A point outside the box is binned in the nearest edge cell: clamping moves it closer to
    everything inside the box, so a query still reads every cell a vertex within its radius
    can be in.
    """

    def __init__(self, bounds_min, bounds_max, cell: float):
        lo = np.asarray(bounds_min, dtype=float)
        hi = np.asarray(bounds_max, dtype=float)
        self.origin = (float(lo[0]), float(lo[1]))
        self.inverse = 1.0 / cell
        self.shape = tuple(int(n) for n in np.maximum(1, np.ceil((hi - lo) / cell)))
        self.cells: dict[tuple[int, int], list[tuple[float, float]]] = {}

    def _index(self, value: float, axis: int) -> int:
        c = math.floor((value - self.origin[axis]) * self.inverse) if math.isfinite(value) else 0
        return min(max(c, 0), self.shape[axis] - 1)

    def add(self, points: np.ndarray) -> None:
        """Put the vertices (k, 2) into their cells."""
        for x, y in points.tolist():
            self.cells.setdefault((self._index(x, 0), self._index(y, 1)), []).append((x, y))

    def near(self, x: float, y: float, radius: float) -> bool:
        """True when a vertex lies closer than ``radius`` to (x, y)."""
        cx, cy = self._index(x, 0), self._index(y, 1)
        reach = math.ceil(radius * self.inverse)
        r2 = radius * radius
        for gx in range(max(cx - reach, 0), min(cx + reach, self.shape[0] - 1) + 1):
            for gy in range(max(cy - reach, 0), min(cy + reach, self.shape[1] - 1) + 1):
                for px, py in self.cells.get((gx, gy), ()):
                    dx = px - x
                    dy = py - y
                    if dx * dx + dy * dy < r2:
                        return True
        return False


def _inside(point: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    return bool(np.all((lo <= point) & (point <= hi)))


def _candidate(velocity, seed, params, grid, d_test, should_stop) -> Streamline:
    """The line through ``seed`` (2,), both directions stopped near the accepted lines."""
    events = standard_events(params, 2)
    events.insert(1, Proximity(grid, d_test))  # after the box test, as the compiled tracer
    seeds = seed[None, :]
    traces = trace_heads(
        velocity, np.repeat(seeds, 2, axis=0), np.array([1.0, -1.0]), params, events, should_stop
    )
    (line,) = join_heads(traces, seeds)
    return line


def evenly_spaced_lines(
    velocity: Velocity,
    params: TraceParams,
    d_sep: float,
    d_test: float,
    first: np.ndarray,
    max_lines: int,
    should_stop: Callable[[], bool] | None = None,
    batch_lines: int = EVENLY_SPACED_BATCH,
) -> Iterator[list[Streamline]]:
    """Evenly spaced lines in batches of ``batch_lines`` (arguments as :func:`check_arguments`).

    Parameters
    ----------
    velocity : callable
        ``(m, 2) -> (m, 2)``.
    params : TraceParams
        With 2D bounds and ``step <= d_test``.
    d_sep, d_test : float
        Separation of the seeds from the accepted lines, and of the lines' vertices.
    first : ndarray, shape (k, 2)
        The queue's start (:func:`first_seeds`).
    max_lines : int
    should_stop : callable, optional
        Polled before each batch and while tracing; True raises TraceCancelled.
    batch_lines : int

    Yields
    ------
    list of Streamline
        The next accepted lines, in acceptance order (never empty).
    """
    lo = np.asarray(params.bounds_min, dtype=float)
    hi = np.asarray(params.bounds_max, dtype=float)
    traced = tracing_params(params, d_test)
    stride = side_seed_stride(d_sep, params.step)
    grid = OccupancyGrid(lo, hi, d_test)
    queue = deque(np.asarray(first, dtype=float))
    done = 0
    while done < max_lines:
        if should_stop is not None and should_stop():
            raise TraceCancelled("evenly spaced streamlines cancelled")
        target = min(max_lines, done + batch_lines)
        batch: list[Streamline] = []
        while done + len(batch) < target and queue:
            seed = queue.popleft()
            if not _inside(seed, lo, hi) or grid.near(float(seed[0]), float(seed[1]), d_sep):
                continue
            line = _candidate(velocity, seed, traced, grid, d_test, should_stop)
            if line.points.shape[0] < 2:
                continue
            grid.add(line.points)
            queue.extend(side_seeds(line.points, d_sep, stride))
            batch.append(line)
        if not batch:
            return
        done += len(batch)
        yield batch
        if not queue:
            return
