"""What a projection fits (``ProjectionOptions``) and one fit of the data with those options."""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from jetsolve.field.grid_field import GridField
from jetsolve.field.sampling import GridSpec
from jetsolve.fit.grid_fit import METHODS, fit_grid
from jetsolve.fit.least_squares import FitResult
from jetsolve.fit.normal_cg import MISFIT_TOL, RTOL
from jetsolve.formats.jetz import PRECISIONS

__all__ = ["LAYOUTS", "ProjectionOptions", "default_spacing", "fit_with_options", "machine_cores"]

LAYOUTS = ("grid", "poisson", "adaptive")


@dataclass(frozen=True)
class ProjectionOptions:
    """What to fit.  ``spacing`` is in world units; ``sigma`` None means automatic.

    ``counts`` (grid layout) is the lattice's particles per axis, which a ratio fit chooses;
    ``precision`` the storage of the .jetz file the report measures ("float32", "float16").
    """

    layout: str = "grid"
    spacing: float | None = None
    particles: int | None = None
    counts: tuple | None = None
    sigma: float | None = None
    order: int = 0
    ridge: float = 1e-8
    seed: int = 0
    holdout: float = 0.15
    #: "auto", "sparse" (design matrix, direct solve) or "matrix-free" (CGLS, numba); see fit_grid.
    method: str = "auto"
    #: Stopping rules of the iterative fits (``normal_cg``): the normal-equation residual
    #: against |A| |r|, the estimated misfit still to gain (relative to |r|^2), iterations.
    rtol: float = RTOL
    misfit_tol: float = MISFIT_TOL
    maxiter: int = 500
    precision: str = "float32"
    #: float32 files past this many bytes get their mantissas rounded until they fit
    #: (``jetz_io.store_fit``); a ratio fit sets it to its budget.
    max_bytes: int | None = None
    #: Cores the fit may keep busy: the lattice route's products on this many threads, and a
    #: ratio fit's order sweeps side by side in processes (``ratio_fit``; the side process is
    #: spawned, so a script that calls it needs the ``if __name__ == "__main__"`` guard).  A
    #: Dask worker's fits keep 1: the cluster runs one worker per core.
    cores: int = 1

    def __post_init__(self):
        if self.layout not in LAYOUTS:
            raise ValueError(f"layout must be one of {LAYOUTS}, got {self.layout!r}")
        if self.order not in (0, 1):
            raise ValueError(f"order must be 0 or 1, got {self.order}")
        if self.spacing is not None and not self.spacing > 0:
            raise ValueError(f"spacing must be > 0, got {self.spacing}")
        if self.particles is not None and self.particles < 1:
            raise ValueError(f"particles must be >= 1, got {self.particles}")
        if self.counts is not None:
            if self.layout != "grid" or any(int(c) < 1 for c in self.counts):
                raise ValueError(f"counts (>= 1 each) need the grid layout, got {self.counts}")
            object.__setattr__(self, "counts", tuple(int(c) for c in self.counts))
        if self.precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {PRECISIONS}, got {self.precision!r}")
        if self.sigma is not None and not self.sigma > 0:
            raise ValueError(f"sigma must be > 0, got {self.sigma}")
        if not 0 < self.holdout < 0.5:
            raise ValueError(f"holdout must be in (0, 0.5), got {self.holdout}")
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        if not 0 < self.rtol < 1:
            raise ValueError(f"rtol must be in (0, 1), got {self.rtol}")
        if not 0 < self.misfit_tol < 1:
            raise ValueError(f"misfit_tol must be in (0, 1), got {self.misfit_tol}")
        if self.max_bytes is not None and self.max_bytes < 1:
            raise ValueError(f"max_bytes must be >= 1, got {self.max_bytes}")
        if self.maxiter < 1:
            raise ValueError(f"maxiter must be >= 1, got {self.maxiter}")
        if isinstance(self.cores, bool) or not isinstance(self.cores, int) or self.cores < 1:
            raise ValueError(f"cores must be an integer >= 1, got {self.cores!r}")


def machine_cores() -> int:
    """The cores this process may run on (its CPU affinity where the system has one), for
    ``ProjectionOptions.cores``."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def default_spacing(grid: GridSpec, options: ProjectionOptions) -> float:
    """World spacing from ``counts``, ``spacing`` or ``particles`` (default: 1 particle per
    4^d voxels)."""
    if options.counts is not None:
        return float(np.mean((grid.bounds_max - grid.bounds_min) / np.array(options.counts)))
    if options.spacing is not None:
        return float(options.spacing)
    volume = float(np.prod(grid.bounds_max - grid.bounds_min))
    count = (
        options.particles
        if options.particles is not None
        else max(1, int(np.prod(grid.resolution)) // 4**grid.dim)
    )
    return (volume / count) ** (1.0 / grid.dim)


def fit_with_options(
    data: GridField,
    positions,
    sigma,
    options: ProjectionOptions,
    *,
    weights=None,
    maxiter=None,
    misfit_tol=None,
    warm_start=None,
    progress=None,
    should_stop=None,
) -> FitResult:
    """One least-squares fit on (the weighted samples of) the data grid.

    ``grid_fit.fit_grid`` picks the method from ``options.method`` and the problem's size.
    """
    return fit_grid(
        data.grid,
        data.velocity,
        positions,
        sigma,
        options.order,
        weights=weights,
        method=options.method,
        ridge=options.ridge,
        warm_start=warm_start,
        rtol=options.rtol,
        misfit_tol=misfit_tol or options.misfit_tol,
        maxiter=maxiter or options.maxiter,
        threads=options.cores,
        progress=progress,
        should_stop=should_stop,
    )
