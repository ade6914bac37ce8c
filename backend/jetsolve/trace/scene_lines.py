"""Streamlines of a scene for display: seeding and step choices tied to the scene's size.

2D scenes get evenly spaced lines (Jobard-Lefer) seeded first around the
particles; 3D scenes get rings of seeds around every particle, then a jittered
grid, within a seed budget.

For live editing, :func:`iter_progressive_batches` first yields a coarse pass
(a few short RK4 lines through the most telling seeds, so something shows at
once), then the full set exactly as :func:`iter_scene_batches` traces it.

Which field the lines follow is :attr:`PreviewSettings.field`:

- ``"exact"`` (the default: REST, CLI, exports): the compiled tracer on the
  exact (truncated at the field's tol) particle sums;
- ``"grid"`` (the live session's full pass): the compiled tracer on the velocity
  sampled on a grid of cell sigma_min / ``GRID_CELLS_PER_SIGMA[d]`` (6 in 2D, 3 in
  3D) and interpolated with cubic B-splines (``_compiled_field.py``: velocity
  error ~3e-4 in 2D, ~3e-3 in 3D of the largest speed); faster, and within the
  bound ``tests/jetsolve/trace/test_compiled.py`` states of the exact lines;
- ``"reference"``: the numpy reference tracer (the same rules) on ``JetField.velocity``.

The coarse pass always follows the exact field (a few lines need no grid).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from jetsolve.scene.pipeline import SceneSolution, solve_scene
from jetsolve.trace._compiled_field import FastField
from jetsolve.trace.streamlines import (
    Streamline,
    TraceCancelled,
    TraceParams,
    budget,
    grid_seeds_3d,
    iter_evenly_spaced_2d,
    iter_streamline_batches,
    particle_ring_seeds,
    trace_streamlines,
)

#: Steps per line separation; the step must stay below d_test = d_sep / 2.  Few steps keep the
#: vertices few (the live session's 2D latency); vertices at most d_sep / 3 apart are still closer
#: than the proximity test's d_test, and lines stay sqrt(d_test^2 - h^2 / 4) = 0.47 d_sep apart.
STEPS_PER_SEPARATION = 3
#: 3D lines: steps per scene extent, and the longest line per direction in extents.
STEPS_PER_EXTENT_3D = 80
LINE_LENGTH_3D = 1.5
#: Largest turn of one RK4 step, radians (TraceParams.max_turn; about 11.5 degrees): steps are
#: shortened where a line curls, so a vortex core about a step wide is drawn round, not as a
#: polygon (fixed steps turn by most of a radian per vertex round the 2D vortex pair's cores).
MAX_TURN = 0.2
#: 3D lines: about 17 degrees (a tighter limit makes a 3D full pass markedly slower, and 3D
#: views show the lines in perspective, smaller).
MAX_TURN_3D = 0.3
#: Coarse pass: RK4 steps per scene extent (the step; a line runs one extent per direction).
COARSE_STEPS = 32
#: Coarse pass: steps per direction at most (turn-limited steps are down to step / 16 long).
COARSE_MAX_STEPS = 16 * COARSE_STEPS
#: Coarse pass: default number of lines.
COARSE_LINES = 12
#: Pass names, in the order :func:`iter_progressive_batches` yields them.
PASSES = ("coarse", "full")
#: Fields the lines can follow (see the module notes).
FIELDS = ("exact", "grid", "reference")

__all__ = [
    "COARSE_LINES",
    "COARSE_MAX_STEPS",
    "COARSE_STEPS",
    "FIELDS",
    "PASSES",
    "PreviewSettings",
    "PreviewBatch",
    "StreamlineResult",
    "coarse_lines",
    "coarse_params",
    "iter_progressive_batches",
    "iter_scene_batches",
    "scene_velocity",
    "streamlines_for_scene",
    "trace_params",
]


@dataclass(frozen=True)
class PreviewSettings:
    """How many lines and how they are integrated.

    ``density`` sets the 2D line separation as extent / density; 3D uses
    ``max_lines`` seeds.  ``max_steps`` caps the steps per direction of a line
    (None: only the scene-derived cap of :func:`trace_params`).  ``field`` is
    one of :data:`FIELDS` (see the module notes).
    """

    max_lines: int = 200
    density: float = 24.0
    method: str = "rk4"
    seed: int = 0
    max_steps: int | None = None
    field: str = "exact"

    def __post_init__(self):
        if not 1 <= int(self.max_lines) <= 100_000:
            raise ValueError(f"max_lines must be in [1, 100000], got {self.max_lines}")
        if not 2.0 <= float(self.density) <= 400.0:
            raise ValueError(f"density must be in [2, 400], got {self.density}")
        if self.max_steps is not None and not (
            isinstance(self.max_steps, int)
            and not isinstance(self.max_steps, bool)
            and self.max_steps >= 1
        ):
            raise ValueError(f"max_steps must be an integer >= 1 or None, got {self.max_steps!r}")
        if self.field not in FIELDS:
            raise ValueError(f"field must be one of {FIELDS}, got {self.field!r}")


@dataclass(frozen=True)
class StreamlineResult:
    """Lines of a solved scene, with the solve report and warnings."""

    lines: list
    warnings: list
    solve_report: dict | None
    solution: SceneSolution


def trace_params(solution: SceneSolution, settings: PreviewSettings) -> TraceParams:
    """Integration parameters scaled to the scene's bounds."""
    scene = solution.scene
    extent = float(np.max(scene.bounds_max - scene.bounds_min))
    d_sep = extent / settings.density
    step = d_sep / STEPS_PER_SEPARATION
    max_length = math.inf
    if scene.dim == 3:
        # 3D lines have no neighbour to stop them and often circle for ever: cap their length.
        step = extent / STEPS_PER_EXTENT_3D
        max_length = LINE_LENGTH_3D * extent
    max_steps = int(8 * extent / step)
    if settings.max_steps is not None:
        max_steps = min(max_steps, settings.max_steps)
    return TraceParams(
        method=settings.method,
        step=step,
        max_turn=_max_turn(scene.dim) if settings.method == "rk4" else None,
        max_steps=max_steps,
        max_length=max_length,
        min_speed=1e-6 * max(1.0, _speed_scale(solution)),
        bounds_min=tuple(scene.bounds_min.tolist()),
        bounds_max=tuple(scene.bounds_max.tolist()),
    )


def _max_turn(dim: int) -> float:
    """The turn limit of the RK4 steps of a ``dim`` scene's lines (both passes)."""
    return MAX_TURN if dim == 2 else MAX_TURN_3D


def _speed_scale(solution: SceneSolution) -> float:
    f = solution.field
    if f.n == 0:
        return 0.0
    return float(np.linalg.norm(f.velocity(f.positions), axis=1).max(initial=0.0))


def scene_velocity(solution: SceneSolution, field: str):
    """What the tracer follows for ``field`` (one of :data:`FIELDS`).

    A FastField (the compiled tracer) or ``JetField.velocity`` (the reference).
    """
    if field not in FIELDS:
        raise ValueError(f"field must be one of {FIELDS}, got {field!r}")
    jet = solution.field
    if field == "reference" or jet.n == 0:
        return jet.velocity
    scene = solution.scene
    return FastField.for_field(jet, field, scene.bounds_min, scene.bounds_max)


def iter_scene_batches(
    solution: SceneSolution,
    settings: PreviewSettings,
    *,
    batch_size: int = 64,
    should_stop: Callable[[], bool] | None = None,
) -> Iterator[list]:
    """Streamlines of a solved scene in batches, the most telling lines first."""
    field = solution.field
    if field.n == 0:
        return
    params = trace_params(solution, settings)
    velocity = scene_velocity(solution, settings.field)
    scene = solution.scene
    rings = particle_ring_seeds(field.positions, field.sigma, per_ring=4 if scene.dim == 2 else 6)
    if scene.dim == 2:
        extent = float(np.max(scene.bounds_max - scene.bounds_min))
        inside = np.all((rings > scene.bounds_min) & (rings < scene.bounds_max), axis=1)
        yield from iter_evenly_spaced_2d(
            velocity,
            params,
            extent / settings.density,
            seed=settings.seed,
            max_lines=settings.max_lines,
            initial_seeds=rings[inside],
            should_stop=should_stop,
        )
        return
    grid = grid_seeds_3d(scene.bounds_min, scene.bounds_max, settings.max_lines, seed=settings.seed)
    seeds = budget([rings, grid], settings.max_lines)
    inside = np.all((seeds > scene.bounds_min) & (seeds < scene.bounds_max), axis=1)
    yield from iter_streamline_batches(
        velocity, seeds[inside], params, batch_size, should_stop=should_stop
    )


@dataclass(frozen=True)
class PreviewBatch:
    """Lines of one batch of a progressive preview.

    ``kind`` is ``"coarse"`` or ``"full"`` (see :data:`PASSES`); ``lines`` is a
    list of :class:`~jetsolve.trace.streamlines.Streamline`.
    """

    kind: str
    lines: list


def _priority_seeds(solution: SceneSolution, count: int, seed: int) -> np.ndarray:
    """Up to ``count`` seeds inside the box: particle rings first, then a grid. Shape (k, d)."""
    field, scene = solution.field, solution.scene
    lo, hi = scene.bounds_min, scene.bounds_max
    rings = particle_ring_seeds(field.positions, field.sigma, per_ring=4 if scene.dim == 2 else 6)
    if scene.dim == 2:
        axes = [np.linspace(lo[i], hi[i], 6)[1:-1] for i in range(2)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    else:
        grid = grid_seeds_3d(lo, hi, count, seed=seed)
    inside = lambda pts: pts[np.all((pts > lo) & (pts < hi), axis=1)]  # noqa: E731
    return budget([inside(rings), inside(grid)], count)


def coarse_params(solution: SceneSolution) -> TraceParams:
    """Turn-limited RK4 with a step of extent / COARSE_STEPS, one extent per direction."""
    scene = solution.scene
    extent = float(np.max(scene.bounds_max - scene.bounds_min))
    return TraceParams(
        method="rk4",
        step=extent / COARSE_STEPS,
        max_turn=_max_turn(scene.dim),
        max_steps=COARSE_MAX_STEPS,
        max_length=extent,
        min_speed=1e-6 * max(1.0, _speed_scale(solution)),
        bounds_min=tuple(scene.bounds_min.tolist()),
        bounds_max=tuple(scene.bounds_max.tolist()),
    )


def coarse_lines(
    solution: SceneSolution,
    count: int = COARSE_LINES,
    *,
    seed: int = 0,
    should_stop: Callable[[], bool] | None = None,
    field: str = "exact",
) -> list:
    """A few short RK4 streamlines through the most telling seeds, for a first look.

    Parameters
    ----------
    solution : SceneSolution
    count : int
        Most lines (>= 0); seeds come from rings around the particles, then a grid.
    seed : int
        Jitter of the 3D grid seeds.
    should_stop : callable, optional
        Polled between chunks of steps; returning True raises
        :class:`~jetsolve.trace.streamlines.TraceCancelled`.
    field : str
        One of :data:`FIELDS`; "grid" is traced on the exact field all the same
        (a grid costs more than these few lines).

    Returns
    -------
    list of Streamline
        At most ``count`` lines, each with at most ``2 * COARSE_MAX_STEPS + 2`` vertices.
    """
    if isinstance(count, bool) or int(count) != count or count < 0:
        raise ValueError(f"count must be an integer >= 0, got {count!r}")
    if solution.field.n == 0 or count == 0:
        return []
    seeds = _priority_seeds(solution, int(count), seed)
    velocity = scene_velocity(solution, "reference" if field == "reference" else "exact")
    return trace_streamlines(velocity, seeds, coarse_params(solution), should_stop)


def iter_progressive_batches(
    solution: SceneSolution,
    settings: PreviewSettings,
    *,
    coarse_count: int = COARSE_LINES,
    batch_size: int = 64,
    should_stop: Callable[[], bool] | None = None,
) -> Iterator[PreviewBatch]:
    """The coarse pass (one batch, skipped when ``coarse_count`` is 0), then the full set.

    The full pass yields exactly the batches of :func:`iter_scene_batches` (so
    its lines equal those of :func:`streamlines_for_scene` with the same
    settings).  Once ``should_stop()`` returns True the iterator ends without
    yielding the unfinished batch.

    Yields
    ------
    PreviewBatch
        ``kind="coarse"`` first (at most ``coarse_count`` lines), then
        ``kind="full"`` batches.
    """
    count = min(int(coarse_count), settings.max_lines)
    if count > 0:
        try:
            lines = coarse_lines(
                solution, count, seed=settings.seed, should_stop=should_stop, field=settings.field
            )
        except TraceCancelled:
            return
        if lines:
            yield PreviewBatch("coarse", lines)
    if should_stop is not None and should_stop():
        return
    for batch in iter_scene_batches(
        solution, settings, batch_size=batch_size, should_stop=should_stop
    ):
        yield PreviewBatch("full", batch)


def streamlines_for_scene(
    doc,
    *,
    max_lines: int = 200,
    seed: int = 0,
    method: str = "rk4",
    density: float = 24.0,
    max_steps: int | None = None,
    field: str = "exact",
    max_constrained: int | None = None,
) -> StreamlineResult:
    """Solve a scene document and trace its streamlines (the REST endpoint's work).

    ``max_constrained`` bounds the constrained particles the scene may expand to
    (``pipeline.gather_constraints``).

    Raises
    ------
    SceneError
        Invalid scene or unsolvable system, with the JSON pointer of the cause.
    ValueError
        Invalid settings.
    """
    settings = PreviewSettings(
        max_lines=max_lines,
        density=density,
        method=method,
        seed=seed,
        max_steps=max_steps,
        field=field,
    )
    solution = solve_scene(doc, max_constrained=max_constrained)
    lines: list[Streamline] = []
    for batch in iter_scene_batches(solution, settings):
        lines.extend(batch)
    report = solution.report() if solution.solve is not None else None
    return StreamlineResult(lines[: settings.max_lines], list(solution.warnings), report, solution)
