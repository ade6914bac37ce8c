"""Projecting a sampled velocity field onto jet particles (thesis 6.1-6.2, 6.4.1).

A simulation cache becomes a compact, exactly divergence-free set of free
particles that can be edited and re-sampled at any resolution.  Steps: a layout
(regular grid, Poisson disk, or adaptive: greedy insertion at the worst
residual), a sigma (given, or chosen on held-out samples), a fit (exact
collocation when the particles sit on samples, least squares otherwise), and a
report against the naive baseline at equal storage (the grid downsampled and
linearly upsampled).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field as dataclass_field
from typing import Callable

import numpy as np

from .basis import remove_trace
from .field import JetField
from .fit import FitResult, fit_least_squares
from .gridfield import GridField
from .layouts import grid_points, poisson_disk
from .sampling import GridSpec, sample_velocity
from .solve import solve_momenta

LAYOUTS = ("grid", "poisson", "adaptive")
#: sigma / spacing ratios tried by the automatic choice and the sweep.
SIGMA_RATIOS = (0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0)
PERCENTILES = (50, 90, 99)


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
            p = {"position": f.positions[b].tolist(), "sigma": float(f.sigma[b]), "momentum": f.momenta[b].tolist()}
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
            "meta": {"projection": {k: self.report[k] for k in ("relativeL2", "particles", "sigma", "layout")}},
        }


def default_spacing(grid: GridSpec, options: ProjectionOptions) -> float:
    """World spacing from ``spacing`` or ``particles`` (default: 1 particle per 4^d voxels)."""
    if options.spacing is not None:
        return float(options.spacing)
    volume = float(np.prod(grid.bounds_max - grid.bounds_min))
    count = options.particles if options.particles is not None else max(1, int(np.prod(grid.resolution)) // 4**grid.dim)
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


def _relative_error(field: JetField, x, v) -> float:
    return float(np.linalg.norm(field.velocity(x) - v) / max(np.linalg.norm(v), 1e-300))


def sigma_sweep(data: GridField, positions, spacing: float, options: ProjectionOptions, ratios=SIGMA_RATIOS, should_stop=None):
    """Held-out error and condition estimate of fits at sigma = ratio * spacing."""
    x, v = data.points(), data.values()
    train, held = _split(len(x), options.holdout, options.seed)
    rows = []
    for ratio in ratios:
        sigma = ratio * spacing
        fit = fit_least_squares(x[train], v[train], positions, sigma, options.order, ridge=options.ridge, should_stop=should_stop)
        rows.append(SweepRow(sigma, ratio, _relative_error(fit.field, x[held], v[held]), _relative_error(fit.field, x[train], v[train]), fit.condition))
    return tuple(rows)


def local_sigma(positions, ratio: float, spacing: float) -> np.ndarray:
    """Per-particle sigma = ratio * distance to the nearest neighbour (capped at ratio * spacing)."""
    from scipy.spatial import cKDTree

    if positions.shape[0] < 2:
        return np.full(positions.shape[0], ratio * spacing)
    dist = cKDTree(positions).query(positions, k=2)[0][:, 1]
    return ratio * np.clip(dist, 0.25 * spacing, spacing)


def _adaptive_positions(data: GridField, base, spacing, ratio, target: int, options: ProjectionOptions, should_stop=None):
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
        fit = fit_least_squares(x, v, positions, sigma, options.order, ridge=options.ridge, should_stop=should_stop)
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


def _best_local_sigma(data: GridField, positions, spacing, options: ProjectionOptions, should_stop=None):
    x, v = data.points(), data.values()
    train, held = _split(len(x), options.holdout, options.seed)
    best = None
    for ratio in SIGMA_RATIOS:
        sigma = local_sigma(positions, ratio, spacing)
        fit = fit_least_squares(x[train], v[train], positions, sigma, options.order, ridge=options.ridge, should_stop=should_stop)
        err = _relative_error(fit.field, x[held], v[held])
        if best is None or err < best[0]:
            best = (err, sigma)
    return best[1]


def collocate(data: GridField, stride: int, sigma: float, order: int = 0, ridge: float = 0.0) -> JetField:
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
    return {"resolution": list(coarse), "floats": int(np.prod(coarse) * data.dim), **error_metrics(up.values(), data.values())}


def error_metrics(got, want) -> dict:
    err = np.linalg.norm(got - want, axis=1)
    return {
        "relativeL2": float(np.linalg.norm(got - want) / max(np.linalg.norm(want), 1e-300)),
        "rms": float(np.sqrt(np.mean(err**2))),
        "max": float(err.max()),
        "percentiles": {str(p): float(np.percentile(err, p)) for p in PERCENTILES},
    }


def project(
    data: GridField,
    options: ProjectionOptions = ProjectionOptions(),
    *,
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> ProjectionResult:
    """Fit particles to a sampled field and report the error against the baseline."""
    started = time.perf_counter()
    say = progress or (lambda _f: None)
    if not np.any(data.velocity):
        raise ValueError("the field is zero everywhere: there is nothing to fit")
    spacing = default_spacing(data.grid, options)
    if options.layout == "adaptive":
        target = options.particles or grid_points(data.grid.bounds_min, data.grid.bounds_max, spacing=spacing).shape[0]
        base_spacing = spacing * 2 ** (1.0 / data.dim)  # start from half the count
        positions = grid_points(data.grid.bounds_min, data.grid.bounds_max, spacing=base_spacing)
    else:
        positions = layout_positions(data, options, spacing)
        base_spacing = spacing
    say(0.05)
    sweep = ()
    if options.sigma is None:
        sweep = sigma_sweep(data, positions, base_spacing, options, should_stop=should_stop)
        sigma = min(sweep, key=lambda r: r.holdout_error).sigma
    else:
        sigma = options.sigma
    say(0.4)
    if options.layout == "adaptive":
        positions, _ = _adaptive_positions(data, positions, base_spacing, sigma / base_spacing, target, options, should_stop)
        # The denser layout wants its own sigma: re-choose the ratio to the local spacing on held-out samples.
        sigma = _best_local_sigma(data, positions, base_spacing, options, should_stop)
    say(0.7)
    x, v = data.points(), data.values()
    fit = fit_least_squares(x, v, positions, sigma, options.order, ridge=options.ridge, should_stop=should_stop)
    say(0.9)
    report = _report(data, fit, sigma, spacing, options, time.perf_counter() - started)
    recon = sample_velocity(fit.field, data.grid, dtype=float)
    err = np.linalg.norm(recon - data.velocity, axis=-1)
    error_slice = err if data.dim == 2 else err[:, :, err.shape[2] // 2]
    say(1.0)
    return ProjectionResult(fit, float(np.mean(sigma)), sweep, report, error_slice)


def _report(data: GridField, fit: FitResult, sigma, spacing, options, elapsed) -> dict:
    f = fit.field
    x, v = data.points(), data.values()
    recon = sample_velocity(f, data.grid, dtype=float)
    recon_field = GridField(recon, data.grid.bounds_min, data.grid.bounds_max)
    d = data.dim
    per_particle = d + d + 1 + (d * d if options.order == 1 else 0)  # position, momentum, sigma (+ mu)
    floats = f.n * per_particle
    grid_bytes = int(np.prod(data.grid.resolution) * d * 4)
    div_in = np.abs(data.divergence())
    div_fd = np.abs(recon_field.divergence())
    div_analytic = np.abs(f.divergence(x))
    scene_bytes = len(json.dumps(ProjectionResult(fit, sigma, (), {"relativeL2": 0, "particles": 0, "sigma": 0, "layout": ""}, np.zeros(1)).scene_document(data.grid.bounds_min, data.grid.bounds_max)).encode())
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
        "bytes": {"sceneJson": scene_bytes, "particleFloat32": floats * 4, "gridFloat32": grid_bytes},
        "compressionRatio": grid_bytes / (floats * 4),
        "condition": fit.condition,
        "method": fit.method,
        "seconds": elapsed,
        "baseline": baseline_error(data, floats),
    }
