"""Projecting a sampled velocity field onto jet particles (thesis 6.1-6.2, 6.4.1).

A simulation cache becomes a compact, exactly divergence-free set of free
particles that can be edited and re-sampled at any resolution.  Steps: a layout
(regular grid, Poisson disk, or adaptive: greedy insertion at the worst
residual), a sigma (given, or chosen on held-out samples), a fit (exact
collocation when the particles sit on samples, least squares otherwise), and a
report against the naive baseline at equal storage (the grid downsampled and
linearly upsampled).

Fits go through ``grid_fit.fit_grid`` (``projection_options.fit_with_options``): particles on
a lattice take the exact lattice normal equations with a two-level Schwarz preconditioner,
others the sparse design matrix and a direct solve while it fits, matrix-free CG past
``grid_fit.SPARSE_AUTO_NONZEROS`` entries.  Every fit of the sigma choice (``sigma_sweep``)
and the final fit run to the least-squares optimum (``normal_cg``); the report
(``projection_report``) says whether they converged and why they stopped.  The intermediate
fits of the adaptive layout, which only say where to insert particles, are capped at
``ADAPTIVE_MAXITER`` iterations.  ``project(..., warm_start=...)`` starts the iteration from
a previous fit with the same particles.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from dataclasses import field as dataclass_field

import numpy as np

from jetsolve.field.grid_field import GridField
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import sample_velocity
from jetsolve.fit.jetz_io import store_fit
from jetsolve.fit.least_squares import FitResult
from jetsolve.fit.projection_options import ProjectionOptions, default_spacing, fit_with_options
from jetsolve.fit.projection_report import projection_report, scene_document
from jetsolve.fit.sigma_sweep import (
    best_local_sigma,
    local_sigma,
    sigma_sweep,
    uses_matrix_free,
)
from jetsolve.formats.jetz_numbers import MANTISSA_BITS
from jetsolve.geometry.layouts import grid_points, poisson_disk
from jetsolve.kernel.basis import remove_trace
from jetsolve.solve.momenta import solve_momenta

__all__ = [
    "ADAPTIVE_MAXITER",
    "ProjectionResult",
    "collocate",
    "layout_positions",
    "project",
    "warm_start_field",
]


#: Iterations of the adaptive layout's insertion fits: enough to find the worst residuals.
ADAPTIVE_MAXITER = 15


@dataclass(frozen=True)
class ProjectionResult:
    """The fitted particles, the solved scene document and the report."""

    fit: FitResult
    sigma: float
    sweep: tuple
    report: dict
    #: |u_fit - u| at every sample (float32, shape the grid's resolution), of the stored particles
    error_volume: np.ndarray = dataclass_field(repr=False)
    #: the .jetz file of the particles (``ProjectionOptions.precision``), what the report measures
    jetz: bytes = dataclass_field(default=b"", repr=False)

    @property
    def error_slice(self) -> np.ndarray:
        """The error on the whole 2D grid, or on the middle z slice of a 3D one."""
        err = self.error_volume
        return err if err.ndim == 2 else err[:, :, err.shape[2] // 2]

    def scene_document(self, bounds_min, bounds_max) -> dict:
        """The fitted particles as a scene of free particles, with the report's headline."""
        return scene_document(self.fit.field, self.report, bounds_min, bounds_max)


def layout_positions(data: GridField, options: ProjectionOptions, spacing: float) -> np.ndarray:
    """Particle positions for the grid and Poisson layouts (adaptive starts from a grid)."""
    g = data.grid
    if options.counts is not None:
        return grid_points(g.bounds_min, g.bounds_max, counts=list(options.counts))
    if options.layout == "poisson":
        # Bridson packs about 0.7 / r^d points per unit volume in 2D/3D; r ~ 0.85 spacing gives ~
        # the count.
        return poisson_disk(g.bounds_min, g.bounds_max, 0.85 * spacing, seed=options.seed)
    return grid_points(g.bounds_min, g.bounds_max, spacing=spacing)


def _monotone(progress):
    """``progress`` that never goes back (an iterative fit's own estimate can), or a no-op."""
    if progress is None:
        return lambda _f: None
    best = [0.0]

    def say(f: float) -> None:
        if f > best[0]:
            best[0] = f
            progress(f)

    return say


def _adaptive_positions(
    data: GridField, base, spacing, ratio, target: int, options: ProjectionOptions, should_stop=None
):
    """Greedy insertion: add particles at the samples with the largest residual.

    A new particle keeps 0.35 spacing from the others (so the system stays
    well-posed) and one spacing from the others added in the same round; sigma
    follows the local spacing (``local_sigma``).
    """
    x, v = data.points(), data.values()
    positions = np.asarray(base, dtype=float)
    min_gap = 0.35 * spacing
    while positions.shape[0] < target:
        sigma = local_sigma(positions, ratio, spacing)
        cap = ADAPTIVE_MAXITER if uses_matrix_free(data, positions, sigma, options) else None
        fit = fit_with_options(
            data, positions, sigma, options, maxiter=cap, should_stop=should_stop
        )
        residual = np.linalg.norm(fit.field.velocity(x) - v, axis=1)
        want = min(target - positions.shape[0], max(1, positions.shape[0] // 3))
        added = []
        for s in np.argsort(residual)[::-1]:
            cand = x[s]
            if np.min(np.linalg.norm(positions - cand, axis=1)) < min_gap:
                continue
            if added and np.min(np.linalg.norm(np.array(added) - cand, axis=1)) < spacing:
                continue
            added.append(cand)
            if len(added) == want:
                break
        if not added:
            break
        positions = np.concatenate([positions, np.array(added)])
    return positions, local_sigma(positions, ratio, spacing)


def collocate(
    data: GridField, stride: int, sigma: float, order: int = 0, ridge: float = 0.0
) -> JetField:
    """Exact collocation with particles on every ``stride``-th sample (thesis 6.1.2-6.1.3).

    1-jets also match the central-difference gradient, trace removed.
    """
    if stride < 1:
        raise ValueError(f"stride must be >= 1, got {stride}")
    sl = tuple(slice(None, None, stride) for _ in range(data.dim))
    q = data.grid.points()  # full grid, 'ij' order
    idx = np.arange(q.shape[0]).reshape(data.grid.resolution)[sl].ravel()
    targets = data.values()[idx]
    grads = data.gradient().reshape(-1, data.dim, data.dim)[idx] if order == 1 else None
    if grads is not None:
        grads = remove_trace(grads)[0]
    res = solve_momenta(q[idx], sigma, targets, np.full(idx.size, order), grads, ridge=ridge)
    return JetField(q[idx], res.momenta, res.mu, sigma)


def warm_start_field(previous, dim: int) -> JetField:
    """The particles of a previous fit (a JetField, FitResult, ProjectionResult or scene)."""
    if isinstance(previous, ProjectionResult):
        previous = previous.fit
    if isinstance(previous, FitResult):
        previous = previous.field
    if isinstance(previous, dict):
        from jetsolve.scene.document import parse_scene
        from jetsolve.scene.pipeline import free_field

        scene = parse_scene(previous)
        if any(not p.is_free or p.element is not None for p in scene.particles):
            raise ValueError(
                "warm start: the scene must hold only free particles (a fitted scene), "
                "not constrained particles or elements"
            )
        previous = free_field(scene)
    if not isinstance(previous, JetField):
        raise ValueError(
            "warm start must be a fitted scene, a JetField or a projection result, got "
            f"{type(previous).__name__}"
        )
    if previous.dim != dim:
        raise ValueError(f"warm start is {previous.dim}D but the field is {dim}D")
    if previous.n == 0:
        raise ValueError("warm start has no particles")
    return previous


def _check_warm_layout(warm: JetField, positions, sigma, options: ProjectionOptions) -> None:
    """A warm start is an initial guess for the same unknowns: same particles, order and sigma."""
    hint = (
        "fit with the layout, spacing/particles, order and sigma of the previous fit "
        "(or drop the warm start)"
    )
    if warm.n != positions.shape[0]:
        raise ValueError(
            f"warm start has {warm.n} particles but the {options.layout} layout has "
            f"{positions.shape[0]}: {hint}"
        )
    scale = float(np.abs(positions).max()) + 1.0
    moved = float(np.abs(warm.positions - positions).max())
    if moved > 1e-6 * scale:
        raise ValueError(
            f"warm start particles sit up to {moved:.3g} away from the layout's positions: {hint}"
        )
    if options.order == 0 and warm.mu is not None and np.any(warm.mu):
        raise ValueError(f"warm start has 1-jets but the fit is order 0: {hint}")
    sig = np.broadcast_to(np.asarray(sigma, float), (warm.n,))
    if not np.allclose(warm.sigma, sig, rtol=1e-6):
        raise ValueError(
            f"warm start sigma {float(np.mean(warm.sigma)):.6g} differs from this fit's "
            f"{float(np.mean(sig)):.6g}: {hint}"
        )


def project(
    data: GridField,
    options: ProjectionOptions = ProjectionOptions(),
    *,
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    warm_start=None,
    metadata: dict | None = None,
) -> ProjectionResult:
    """Fit particles to a sampled field and report the error against the baselines.

    The particles are stored as a .jetz file (``ProjectionResult.jetz``, with ``metadata``
    and the fitted box in its header) and the report measures that file: its bytes and the
    field read back from it.

    ``warm_start`` (a previous result, its ``FitResult`` or ``JetField``, or a fitted scene
    document) is the iterative solver's starting point.  Its particles must be the layout's
    (same positions, order and sigma; an adaptive layout takes the warm start's positions and
    sigma instead of inserting particles again).  With ``sigma`` automatic the warm start's
    sigma is used and no sweep runs.  A layout that does not match raises ValueError saying
    what differs.
    """
    started = time.perf_counter()
    say = _monotone(progress)
    if not np.any(data.velocity):
        raise ValueError("the field is zero everywhere: there is nothing to fit")
    spacing = default_spacing(data.grid, options)
    if warm_start is not None:
        return _project_warm(
            data,
            options,
            warm_start_field(warm_start, data.dim),
            spacing,
            started,
            say,
            should_stop,
            metadata,
        )
    if options.layout == "adaptive":
        target = (
            options.particles
            or grid_points(data.grid.bounds_min, data.grid.bounds_max, spacing=spacing).shape[0]
        )
        base_spacing = spacing * 2 ** (1.0 / data.dim)  # start from half the count
        positions = grid_points(data.grid.bounds_min, data.grid.bounds_max, spacing=base_spacing)
    else:
        positions = layout_positions(data, options, spacing)
        base_spacing = spacing
    say(0.05)
    sweep = ()
    if options.sigma is None:
        sweep = sigma_sweep(
            data,
            positions,
            base_spacing,
            options,
            should_stop=should_stop,
            progress=lambda f: say(0.05 + 0.35 * f),
        )
        sigma = min(sweep, key=lambda r: r.holdout_error).sigma
    else:
        sigma = options.sigma
    say(0.4)
    if options.layout == "adaptive":
        positions, _ = _adaptive_positions(
            data, positions, base_spacing, sigma / base_spacing, target, options, should_stop
        )
        # The denser layout wants its own sigma: re-choose the ratio to the local spacing on
        # held-out samples.
        sigma = best_local_sigma(data, positions, base_spacing, options, should_stop)
    say(0.7)
    fit = fit_with_options(
        data,
        positions,
        sigma,
        options,
        progress=lambda f: say(0.7 + 0.2 * f),
        should_stop=should_stop,
    )
    say(0.9)
    return _finish(data, fit, sigma, spacing, options, sweep, started, say, None, metadata)


def _project_warm(
    data: GridField, options, warm: JetField, spacing, started, say, should_stop, metadata
) -> ProjectionResult:
    if options.layout == "adaptive":
        positions, sigma = np.array(warm.positions), np.array(warm.sigma)
    else:
        positions = layout_positions(data, options, spacing)
        sigma = options.sigma if options.sigma is not None else float(np.mean(warm.sigma))
    _check_warm_layout(warm, positions, sigma, options)
    if options.sigma is None and options.layout != "adaptive":
        sigma = np.array(warm.sigma)  # exactly the previous values (they passed the check above)
    say(0.1)
    fit = fit_with_options(
        data,
        positions,
        sigma,
        options,
        warm_start=warm,
        progress=lambda f: say(0.1 + 0.8 * f),
        should_stop=should_stop,
    )
    say(0.9)
    return _finish(data, fit, sigma, spacing, options, (), started, say, warm, metadata)


def _finish(
    data: GridField, fit: FitResult, sigma, spacing, options, sweep, started, say, warm, metadata
) -> ProjectionResult:
    box = {"min": data.grid.bounds_min.tolist(), "max": data.grid.bounds_max.tolist()}
    stored = store_fit(
        fit.field,
        metadata={**(metadata or {}), "bounds": box},
        precision=options.precision,
        max_bytes=options.max_bytes,
    )
    recon = sample_velocity(stored.field, data.grid, dtype=float)
    exact = None
    if options.precision != "float32" or stored.written.mantissa_bits < MANTISSA_BITS:
        exact = sample_velocity(fit.field, data.grid, dtype=float)
    report = projection_report(
        data, fit, sigma, spacing, options, time.perf_counter() - started, stored, recon, exact
    )
    # a direct solve has no use for a starting point; the iterative ones ("CG" in the method) start
    # from it
    report["warmStart"] = {
        "given": warm is not None,
        "used": warm is not None and "CG" in fit.method,
    }
    error_volume = np.linalg.norm(recon - data.velocity, axis=-1).astype(np.float32)
    say(1.0)
    return ProjectionResult(fit, float(np.mean(sigma)), sweep, report, error_volume, stored.data)
