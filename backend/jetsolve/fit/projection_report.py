"""The report of a projection: errors against the input, storage, and the naive baseline."""

from __future__ import annotations

import json

import numpy as np

from jetsolve.field.grid_field import GridField
from jetsolve.field.sampling import sample_velocity
from jetsolve.fit.least_squares import FitResult

__all__ = ["PERCENTILES", "baseline_error", "error_metrics", "projection_report", "scene_document"]

PERCENTILES = (50, 90, 99)


def baseline_error(data: GridField, storage_floats: int) -> dict:
    """Error of the grid downsampled to ~``storage_floats`` floats, then linearly upsampled."""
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


def projection_report(
    data: GridField, fit: FitResult, sigma, spacing, options, elapsed, recon=None
) -> dict:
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
    headline = {"relativeL2": 0, "particles": 0, "sigma": 0, "layout": ""}
    scene_bytes = len(
        json.dumps(scene_document(f, headline, data.grid.bounds_min, data.grid.bounds_max)).encode()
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
        "convergence": {
            "converged": bool(fit.converged),
            "reason": fit.stop,
            "iterations": int(fit.iterations),
            "seconds": float(fit.seconds),
        },
        "seconds": elapsed,
        "baseline": baseline_error(data, floats),
    }


def scene_document(field, report: dict, bounds_min, bounds_max) -> dict:
    """A scene document of the fitted particles (free, with momenta), the report's headline
    (relative L2 error, particle count, sigma, layout) in its meta."""
    particles = []
    for b in range(field.n):
        p = {
            "position": field.positions[b].tolist(),
            "sigma": float(field.sigma[b]),
            "momentum": field.momenta[b].tolist(),
        }
        if field.mu is not None and np.any(field.mu[b]):
            p.update(order=1, mu=field.mu[b].tolist())
        else:
            p["order"] = 0
        particles.append(p)
    return {
        "schemaVersion": 1,
        "dim": field.dim,
        "kernel": {"a": field.a},
        "bounds": {"min": list(map(float, bounds_min)), "max": list(map(float, bounds_max))},
        "particles": particles,
        "elements": [],
        "meta": {
            "projection": {k: report[k] for k in ("relativeL2", "particles", "sigma", "layout")}
        },
    }
