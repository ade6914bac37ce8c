"""Streamlines of a scene for display: seeding and step choices tied to the scene's size.

2D scenes get evenly spaced lines (Jobard-Lefer) seeded first around the
particles; 3D scenes get rings of seeds around every particle, then a jittered
grid, within a seed budget.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterator

import numpy as np

from .pipeline import SceneSolution, solve_scene
from .streamlines import (
    Streamline,
    TraceParams,
    budget,
    grid_seeds_3d,
    iter_evenly_spaced_2d,
    iter_streamline_batches,
    particle_ring_seeds,
)

#: Steps per line separation; the step must stay below d_test = d_sep / 2.
STEPS_PER_SEPARATION = 5


@dataclass(frozen=True)
class PreviewSettings:
    """How many lines and how they are integrated.

    ``density`` sets the 2D line separation as extent / density; 3D uses
    ``max_lines`` seeds.
    """

    max_lines: int = 200
    density: float = 24.0
    method: str = "rk4"
    seed: int = 0

    def __post_init__(self):
        if not 1 <= int(self.max_lines) <= 100_000:
            raise ValueError(f"max_lines must be in [1, 100000], got {self.max_lines}")
        if not 2.0 <= float(self.density) <= 400.0:
            raise ValueError(f"density must be in [2, 400], got {self.density}")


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
    return TraceParams(
        method=settings.method,
        step=step,
        max_steps=int(8 * extent / step),
        min_speed=1e-6 * max(1.0, _speed_scale(solution)),
        bounds_min=tuple(scene.bounds_min.tolist()),
        bounds_max=tuple(scene.bounds_max.tolist()),
    )


def _speed_scale(solution: SceneSolution) -> float:
    f = solution.field
    if f.n == 0:
        return 0.0
    return float(np.linalg.norm(f.velocity(f.positions), axis=1).max(initial=0.0))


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
    scene = solution.scene
    rings = particle_ring_seeds(field.positions, field.sigma, per_ring=4 if scene.dim == 2 else 6)
    if scene.dim == 2:
        extent = float(np.max(scene.bounds_max - scene.bounds_min))
        inside = np.all((rings > scene.bounds_min) & (rings < scene.bounds_max), axis=1)
        yield from iter_evenly_spaced_2d(
            field.velocity, params, extent / settings.density, seed=settings.seed,
            max_lines=settings.max_lines, initial_seeds=rings[inside], should_stop=should_stop,
        )
        return
    grid = grid_seeds_3d(scene.bounds_min, scene.bounds_max, settings.max_lines, seed=settings.seed)
    seeds = budget([rings, grid], settings.max_lines)
    inside = np.all((seeds > scene.bounds_min) & (seeds < scene.bounds_max), axis=1)
    yield from iter_streamline_batches(field.velocity, seeds[inside], params, batch_size, should_stop=should_stop)


def streamlines_for_scene(doc, *, max_lines: int = 200, seed: int = 0, method: str = "rk4", density: float = 24.0) -> StreamlineResult:
    """Solve a scene document and trace its streamlines (the REST endpoint's work).

    Raises
    ------
    SceneError
        Invalid scene or unsolvable system, with the JSON pointer of the cause.
    ValueError
        Invalid settings.
    """
    settings = PreviewSettings(max_lines=max_lines, density=density, method=method, seed=seed)
    solution = solve_scene(doc)
    lines: list[Streamline] = []
    for batch in iter_scene_batches(solution, settings):
        lines.extend(batch)
    report = solution.report() if solution.solve is not None else None
    return StreamlineResult(lines[: settings.max_lines], list(solution.warnings), report, solution)
