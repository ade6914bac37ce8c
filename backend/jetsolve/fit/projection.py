"""Projecting a sampled velocity field onto jet particles (thesis 6.1-6.2, 6.4.1).

A simulation cache becomes a compact, exactly divergence-free set of free
particles that can be edited and re-sampled at any resolution.  Steps: a layout
(regular grid, Poisson disk, or adaptive: greedy insertion at the worst
residual), a sigma (given, or chosen on held-out samples), a fit (exact
collocation when the particles sit on samples, least squares otherwise), and a
report against the naive baseline at equal storage (the grid downsampled and
linearly upsampled).

Fits go through ``fit_grid``: the sparse design matrix and a direct solve for small
inputs, matrix-free CGLS (numba products, no matrix stored) past
``fit_grid.SPARSE_AUTO_NONZEROS`` entries.  Matrix-free sigma sweeps are cut short
(``SWEEP_MAXITER`` iterations per sigma, the most energetic half-box of large inputs,
stop at the first rise of the held-out error), and the final fit stops when its misfit
stalls (``ProjectionOptions.stall``).  ``project(..., warm_start=...)`` starts the
iteration from a previous fit with the same particles.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from dataclasses import field as dataclass_field

import numpy as np

from jetsolve.field.grid_field import GridField
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.fit.grid_fit import METHODS, fit_grid
from jetsolve.fit.least_squares import FitResult
from jetsolve.geometry.layouts import grid_points, poisson_disk
from jetsolve.kernel.basis import remove_trace
from jetsolve.solve.momenta import solve_momenta

__all__ = [
    "LAYOUTS",
    "SIGMA_RATIOS",
    "PERCENTILES",
    "SWEEP_MAXITER",
    "SWEEP_PATIENCE",
    "SWEEP_CROP_SAMPLES",
    "ProjectionOptions",
    "SweepRow",
    "ProjectionResult",
    "default_spacing",
    "layout_positions",
    "sigma_sweep",
    "sweep_crop",
    "local_sigma",
    "collocate",
    "baseline_error",
    "error_metrics",
    "warm_start_field",
    "project",
]

LAYOUTS = ("grid", "poisson", "adaptive")
#: sigma / spacing ratios tried by the automatic choice and the sweep.
SIGMA_RATIOS = (0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0)
PERCENTILES = (50, 90, 99)
#: Matrix-free sweeps (large inputs) stop each sigma's fit after this many CGLS iterations,
#: enough to rank sigma on held-out samples, and stop the sweep once the held-out error has
#: risen for SWEEP_PATIENCE ratios in a row (larger ratios cost ratio^d times more).
SWEEP_MAXITER = 15
SWEEP_PATIENCE = 1
#: Matrix-free sweeps on inputs with more samples than this run on the sub-box with half the
#: extent per axis that holds the most kinetic energy (and the particles in it): sigma / h is
#: chosen where the field is, at 1/2^d of the cost.
SWEEP_CROP_SAMPLES = 40_000


@dataclass(frozen=True)
class ProjectionOptions:
    """What to fit.  ``spacing`` is in world units; ``sigma`` None means automatic."""

    layout: str = "grid"
    spacing: float | None = None
    particles: int | None = None
    sigma: float | None = None
    order: int = 0
    ridge: float = 1e-8
    seed: int = 0
    holdout: float = 0.15
    #: "auto", "sparse" (design matrix, direct solve) or "matrix-free" (CGLS, numba); see fit_grid.
    method: str = "auto"
    #: Stopping rule of the matrix-free final fit (relative normal-equation residual, iterations).
    rtol: float = 1e-5
    maxiter: int = 500
    #: ... and stop once the misfit fell by less than this fraction over 5 iterations (0: off;
    #: measured on the 64^3 plume at 10:1: rel. L2 0.2006 after 108 iterations at 2e-3, 0.2045
    #: after 73 at 5e-3; a warm start continues a quick fit).
    stall: float = 1e-2

    def __post_init__(self):
        if self.layout not in LAYOUTS:
            raise ValueError(f"layout must be one of {LAYOUTS}, got {self.layout!r}")
        if self.order not in (0, 1):
            raise ValueError(f"order must be 0 or 1, got {self.order}")
        if self.spacing is not None and not self.spacing > 0:
            raise ValueError(f"spacing must be > 0, got {self.spacing}")
        if self.particles is not None and self.particles < 1:
            raise ValueError(f"particles must be >= 1, got {self.particles}")
        if self.sigma is not None and not self.sigma > 0:
            raise ValueError(f"sigma must be > 0, got {self.sigma}")
        if not 0 < self.holdout < 0.5:
            raise ValueError(f"holdout must be in (0, 0.5), got {self.holdout}")
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        if not 0 < self.rtol < 1:
            raise ValueError(f"rtol must be in (0, 1), got {self.rtol}")
        if self.maxiter < 1:
            raise ValueError(f"maxiter must be >= 1, got {self.maxiter}")


@dataclass(frozen=True)
class SweepRow:
    sigma: float
    ratio: float
    holdout_error: float
    train_error: float
    condition: float


@dataclass(frozen=True)
class ProjectionResult:
    """The fitted particles, the solved scene document and the report."""

    fit: FitResult
    sigma: float
    sweep: tuple
    report: dict
    error_slice: np.ndarray = dataclass_field(repr=False)

    def scene_document(self, bounds_min, bounds_max) -> dict:
        f = self.fit.field
        particles = []
        for b in range(f.n):
            p = {
                "position": f.positions[b].tolist(),
                "sigma": float(f.sigma[b]),
                "momentum": f.momenta[b].tolist(),
            }
            if f.mu is not None and np.any(f.mu[b]):
                p.update(order=1, mu=f.mu[b].tolist())
            else:
                p["order"] = 0
            particles.append(p)
        return {
            "schemaVersion": 1,
            "dim": f.dim,
            "kernel": {"a": f.a},
            "bounds": {"min": list(map(float, bounds_min)), "max": list(map(float, bounds_max))},
            "particles": particles,
            "elements": [],
            "meta": {
                "projection": {
                    k: self.report[k] for k in ("relativeL2", "particles", "sigma", "layout")
                }
            },
        }


def default_spacing(grid: GridSpec, options: ProjectionOptions) -> float:
    """World spacing from ``spacing`` or ``particles`` (default: 1 particle per 4^d voxels)."""
    if options.spacing is not None:
        return float(options.spacing)
    volume = float(np.prod(grid.bounds_max - grid.bounds_min))
    count = (
        options.particles
        if options.particles is not None
        else max(1, int(np.prod(grid.resolution)) // 4**grid.dim)
    )
    return (volume / count) ** (1.0 / grid.dim)


def layout_positions(data: GridField, options: ProjectionOptions, spacing: float) -> np.ndarray:
    """Particle positions for the grid and Poisson layouts (adaptive starts from a grid)."""
    g = data.grid
    if options.layout == "poisson":
        # Bridson packs about 0.7 / r^d points per unit volume in 2D/3D; r ~ 0.85 spacing gives ~ the count.
        return poisson_disk(g.bounds_min, g.bounds_max, 0.85 * spacing, seed=options.seed)
    return grid_points(g.bounds_min, g.bounds_max, spacing=spacing)


def _split(m: int, fraction: float, seed: int):
    rng = np.random.default_rng(seed)
    mask = rng.random(m) < fraction
    return np.flatnonzero(~mask), np.flatnonzero(mask)


def _train_weights(m: int, train) -> np.ndarray:
    w = np.zeros(m)
    w[train] = 1.0
    return w


def _fit(
    data: GridField,
    positions,
    sigma,
    options: ProjectionOptions,
    *,
    weights=None,
    maxiter=None,
    rtol=None,
    warm_start=None,
    progress=None,
    should_stop=None,
) -> FitResult:
    """One least-squares fit on (the weighted samples of) the data grid; ``fit_grid`` picks the method."""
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
        rtol=rtol or options.rtol,
        maxiter=maxiter or options.maxiter,
        stall=options.stall,
        progress=progress,
        should_stop=should_stop,
    )


def _relative_error(field: JetField, x, v) -> float:
    return float(np.linalg.norm(field.velocity(x) - v) / max(np.linalg.norm(v), 1e-300))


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


def sigma_sweep(
    data: GridField,
    positions,
    spacing: float,
    options: ProjectionOptions,
    ratios=SIGMA_RATIOS,
    should_stop=None,
    progress=None,
):
    """Held-out error and condition estimate of fits at sigma = ratio * spacing.

    ``progress(f)`` is told the fraction of the ratios done (f in [0, 1]; a sweep that stops
    early on a rising error jumps to 1).
    """
    if _iterative(data, positions, ratios[0] * spacing, options):
        data, positions = sweep_crop(data, positions, spacing)
    x, v = data.points(), data.values()
    train, held = _split(len(x), options.holdout, options.seed)
    weights = _train_weights(len(x), train)
    rows = []
    rising = 0
    say = progress or (lambda _f: None)
    for k, ratio in enumerate(ratios):
        sigma = ratio * spacing
        within = lambda f, k=k: say((k + f) / len(ratios))  # noqa: E731 - this ratio's share of the bar
        if _iterative(data, positions, sigma, options):
            fit = _fit(
                data,
                positions,
                sigma,
                options,
                weights=weights,
                maxiter=SWEEP_MAXITER,
                rtol=1e-3,
                progress=within,
                should_stop=should_stop,
            )
        else:
            fit = _fit(data, positions, sigma, options, weights=weights, should_stop=should_stop)
        say((k + 1) / len(ratios))
        rows.append(
            SweepRow(
                sigma,
                ratio,
                _relative_error(fit.field, x[held], v[held]),
                _relative_error(fit.field, x[train], v[train]),
                fit.condition,
            )
        )
        if fit.method.startswith("matrix-free"):
            # larger sigma costs ratio^d more per iteration: stop once the error keeps rising
            best = min(r.holdout_error for r in rows)
            rising = rising + 1 if rows[-1].holdout_error > best else 0
            if rising >= SWEEP_PATIENCE:
                break
    say(1.0)
    return tuple(rows)


def sweep_crop(data: GridField, positions, spacing: float):
    """The sub-box (half the extent per axis) with the most kinetic energy, and its particles.

    Unchanged when the input has at most ``SWEEP_CROP_SAMPLES`` samples.  Particles within
    half a spacing outside the box are kept (they reach its samples).
    """
    res = np.array(data.grid.resolution)
    if int(np.prod(res)) <= SWEEP_CROP_SAMPLES:
        return data, positions
    size = np.maximum(2, res // 2)
    energy = np.sum(data.velocity**2, axis=-1)
    cum = energy
    for k in range(data.dim):  # summed-area table with a zero row in front on every axis
        cum = np.concatenate(
            [np.zeros_like(np.take(cum, [0], axis=k)), np.cumsum(cum, axis=k)], axis=k
        )
    starts = [
        np.arange(0, n - m + 1, max(1, (n - m) // 8)) for n, m in zip(res, size)
    ]  # <= 9 positions per axis
    best, where = -1.0, None
    for corner in np.stack(np.meshgrid(*starts, indexing="ij"), -1).reshape(-1, data.dim):
        total = 0.0
        for bits in np.ndindex(*(2,) * data.dim):  # inclusion-exclusion over the box corners
            idx = tuple(int(c + b * m) for c, b, m in zip(corner, bits, size))
            total += (-1) ** (data.dim - sum(bits)) * cum[idx]
        if total > best:
            best, where = total, corner
    sl = tuple(slice(int(c), int(c + m)) for c, m in zip(where, size))
    h = data.grid.spacing
    lo = data.grid.bounds_min + where * h
    hi = lo + size * h
    keep = np.all((positions >= lo - 0.5 * spacing) & (positions <= hi + 0.5 * spacing), axis=1)
    return GridField(data.velocity[sl], lo, hi), positions[keep]


def _iterative(data: GridField, positions, sigma, options: ProjectionOptions) -> bool:
    """Whether ``fit_grid`` would take the matrix-free path for this fit."""
    from jetsolve.fit.grid_fit import SPARSE_AUTO_NONZEROS, estimated_nonzeros

    if options.method != "auto":
        return options.method == "matrix-free"
    n = positions.shape[0]
    sig = np.broadcast_to(np.asarray(sigma, float), (n,))
    return estimated_nonzeros(data.grid, sig, np.full(n, options.order)) > SPARSE_AUTO_NONZEROS


def local_sigma(positions, ratio: float, spacing: float) -> np.ndarray:
    """Per-particle sigma = ratio * distance to the nearest neighbour (capped at ratio * spacing)."""
    from scipy.spatial import cKDTree

    if positions.shape[0] < 2:
        return np.full(positions.shape[0], ratio * spacing)
    dist = cKDTree(positions).query(positions, k=2)[0][:, 1]
    return ratio * np.clip(dist, 0.25 * spacing, spacing)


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
        cap = SWEEP_MAXITER if _iterative(data, positions, sigma, options) else None
        fit = _fit(data, positions, sigma, options, maxiter=cap, should_stop=should_stop)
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


def _best_local_sigma(
    data: GridField, positions, spacing, options: ProjectionOptions, should_stop=None
):
    full_positions = positions
    if _iterative(data, positions, local_sigma(positions, SIGMA_RATIOS[0], spacing), options):
        data, positions = sweep_crop(data, positions, spacing)
    x, v = data.points(), data.values()
    train, held = _split(len(x), options.holdout, options.seed)
    weights = _train_weights(len(x), train)
    best = None
    for ratio in SIGMA_RATIOS:
        sigma = local_sigma(positions, ratio, spacing)
        iterative = _iterative(data, positions, sigma, options)
        fit = _fit(
            data,
            positions,
            sigma,
            options,
            weights=weights,
            maxiter=SWEEP_MAXITER if iterative else None,
            rtol=1e-3 if iterative else None,
            should_stop=should_stop,
        )
        err = _relative_error(fit.field, x[held], v[held])
        if best is None or err < best[0]:
            best = (err, ratio)
        elif iterative and err > best[0]:
            break  # as in sigma_sweep: wider kernels cost more and the error has started rising
    return local_sigma(full_positions, best[1], spacing)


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


def baseline_error(data: GridField, storage_floats: int) -> dict:
    """Error of the grid downsampled to ~``storage_floats`` float32 values, then linearly upsampled."""
    res = np.array(data.grid.resolution, dtype=float)
    factor = (res.prod() * data.dim / max(storage_floats, 1)) ** (1.0 / data.dim)
    coarse = tuple(int(max(2, round(n / factor))) for n in res)
    up = data.resampled(coarse).resampled(data.grid.resolution)
    return {
        "resolution": list(coarse),
        "floats": int(np.prod(coarse) * data.dim),
        **error_metrics(up.values(), data.values()),
    }


def error_metrics(got, want) -> dict:
    err = np.linalg.norm(got - want, axis=1)
    return {
        "relativeL2": float(np.linalg.norm(got - want) / max(np.linalg.norm(want), 1e-300)),
        "rms": float(np.sqrt(np.mean(err**2))),
        "max": float(err.max()),
        "percentiles": {str(p): float(np.percentile(err, p)) for p in PERCENTILES},
    }


def warm_start_field(previous, dim: int) -> JetField:
    """The particles of a previous fit: a JetField, FitResult, ProjectionResult or scene document."""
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
            f"warm start must be a fitted scene, a JetField or a projection result, got {type(previous).__name__}"
        )
    if previous.dim != dim:
        raise ValueError(f"warm start is {previous.dim}D but the field is {dim}D")
    if previous.n == 0:
        raise ValueError("warm start has no particles")
    return previous


def _check_warm_layout(warm: JetField, positions, sigma, options: ProjectionOptions) -> None:
    """A warm start is an initial guess for the same unknowns: same particles, order and sigma."""
    hint = "fit with the layout, spacing/particles, order and sigma of the previous fit (or drop the warm start)"
    if warm.n != positions.shape[0]:
        raise ValueError(
            f"warm start has {warm.n} particles but the {options.layout} layout has {positions.shape[0]}: {hint}"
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
            f"warm start sigma {float(np.mean(warm.sigma)):.6g} differs from this fit's {float(np.mean(sig)):.6g}: {hint}"
        )


def project(
    data: GridField,
    options: ProjectionOptions = ProjectionOptions(),
    *,
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    warm_start=None,
) -> ProjectionResult:
    """Fit particles to a sampled field and report the error against the baseline.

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
        # The denser layout wants its own sigma: re-choose the ratio to the local spacing on held-out samples.
        sigma = _best_local_sigma(data, positions, base_spacing, options, should_stop)
    say(0.7)
    fit = _fit(
        data,
        positions,
        sigma,
        options,
        progress=lambda f: say(0.7 + 0.2 * f),
        should_stop=should_stop,
    )
    say(0.9)
    return _finish(data, fit, sigma, spacing, options, sweep, started, say, warm=None)


def _project_warm(
    data: GridField, options, warm: JetField, spacing, started, say, should_stop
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
    fit = _fit(
        data,
        positions,
        sigma,
        options,
        warm_start=warm,
        progress=lambda f: say(0.1 + 0.8 * f),
        should_stop=should_stop,
    )
    say(0.9)
    return _finish(data, fit, sigma, spacing, options, (), started, say, warm=warm)


def _finish(
    data: GridField, fit: FitResult, sigma, spacing, options, sweep, started, say, warm
) -> ProjectionResult:
    recon = sample_velocity(fit.field, data.grid, dtype=float)
    report = _report(data, fit, sigma, spacing, options, time.perf_counter() - started, recon=recon)
    # a direct solve has no use for a starting point; the iterative ones ("CG" in the method) start from it
    report["warmStart"] = {
        "given": warm is not None,
        "used": warm is not None and "CG" in fit.method,
    }
    err = np.linalg.norm(recon - data.velocity, axis=-1)
    error_slice = err if data.dim == 2 else err[:, :, err.shape[2] // 2]
    say(1.0)
    return ProjectionResult(fit, float(np.mean(sigma)), sweep, report, error_slice)


def _report(data: GridField, fit: FitResult, sigma, spacing, options, elapsed, recon=None) -> dict:
    f = fit.field
    x, v = data.points(), data.values()
    if recon is None:
        recon = sample_velocity(f, data.grid, dtype=float)
    recon_field = GridField(recon, data.grid.bounds_min, data.grid.bounds_max)
    d = data.dim
    per_particle = (
        d + d + 1 + (d * d if options.order == 1 else 0)
    )  # position, momentum, sigma (+ mu)
    floats = f.n * per_particle
    grid_bytes = int(np.prod(data.grid.resolution) * d * 4)
    div_in = np.abs(data.divergence())
    div_fd = np.abs(recon_field.divergence())
    div_analytic = np.abs(f.divergence(x))
    scene_bytes = len(
        json.dumps(
            ProjectionResult(
                fit,
                sigma,
                (),
                {"relativeL2": 0, "particles": 0, "sigma": 0, "layout": ""},
                np.zeros(1),
            ).scene_document(data.grid.bounds_min, data.grid.bounds_max)
        ).encode()
    )
    return {
        "layout": options.layout,
        "order": options.order,
        "particles": int(f.n),
        "sigma": float(np.mean(sigma)),
        "sigmaRange": [float(np.min(sigma)), float(np.max(sigma))],
        "spacing": float(spacing),
        **error_metrics(recon.reshape(-1, d), v),
        "divergence": {
            "inputFdMax": float(div_in.max()),
            "inputFdMean": float(div_in.mean()),
            "outputAnalyticMax": float(div_analytic.max()),
            "outputFdMax": float(div_fd.max()),
            "outputFdMean": float(div_fd.mean()),
        },
        "bytes": {
            "sceneJson": scene_bytes,
            "particleFloat32": floats * 4,
            "gridFloat32": grid_bytes,
        },
        "compressionRatio": grid_bytes / (floats * 4),
        "condition": fit.condition,
        "method": fit.method,
        "iterations": int(fit.iterations),
        "converged": bool(fit.converged),
        "seconds": elapsed,
        "baseline": baseline_error(data, floats),
    }
