"""The report of a projection: errors against the input, storage in real bytes, and the naive
baselines at the same bytes.

Storage is the .jetz file of the fit (``jetz_io.store_fit``: its real bytes, header and zip
included); the compression ratio is the raw float32 samples of the input against them
(``baselines.raw_bytes``).  Every error is measured on the field read back from that file.
The comparison (``baselines``): the particles, the grid resampled linearly and with cubic
splines and zfp, each in the file's bytes, with relative L2, largest error, percentiles and
finite-difference divergence, and the one-line verdict.
"""

from __future__ import annotations

import json
import math

import numpy as np

from jetsolve.field.grid_field import GridField
from jetsolve.fit.baselines import (
    compare_baselines,
    particle_entry,
    raw_bytes,
    verdict,
)
from jetsolve.fit.jetz_io import StoredFit
from jetsolve.fit.least_squares import FitResult

__all__ = [
    "PERCENTILES",
    "DIVERGENCE_CHECK_SAMPLES",
    "comparison",
    "divergence_check_points",
    "error_metrics",
    "projection_report",
    "scene_document",
]

PERCENTILES = (50, 90, 99)

#: Grid samples at which the report takes the particles' analytic divergence, at most (every
#: k-th sample along each axis beyond that): a check of the kernel's construction, round-off
#: for a divergence-free kernel and plainly not for one that is not, which a sub-grid shows as
#: well as every sample; on every sample of a large grid it costs more than the rest of the
#: report.
DIVERGENCE_CHECK_SAMPLES = 32**3


def divergence_check_points(data: GridField) -> np.ndarray:
    """The grid's samples (M, d), every k-th along each axis so that at most
    ``DIVERGENCE_CHECK_SAMPLES`` remain."""
    res = tuple(int(n) for n in data.grid.resolution)
    stride = 1
    while math.prod(math.ceil(n / stride) for n in res) > DIVERGENCE_CHECK_SAMPLES:
        stride += 1
    sub = data.points().reshape(*res, data.dim)[tuple(slice(None, None, stride) for _ in res)]
    return sub.reshape(-1, data.dim)


def comparison(data: GridField, recon, nbytes: int, divergence_free: bool) -> dict:
    """The particles against the baselines at ``nbytes`` (``baselines``), and the verdict.

    ``baseline`` keeps the shape of the earlier report (the linear resample).
    """
    h = data.grid.spacing
    particles = particle_entry(recon, data.velocity, h, nbytes)
    others = compare_baselines(data.velocity, h, nbytes)
    rows = [particles, *others]
    out = {
        "comparison": [row.as_dict() for row in rows],
        "verdict": verdict(particles, others, divergence_free=divergence_free),
    }
    linear = next((b for b in others if b.method == "linear resample"), None)
    if linear is not None:
        m = linear.metrics
        count = int(np.prod(data.grid.resolution))
        norm = float(np.linalg.norm(data.velocity))
        out["baseline"] = {
            "method": linear.method,
            "resolution": linear.setting["resolution"],
            "floats": linear.nbytes // 4,
            "bytes": linear.nbytes,
            "relativeL2": m.relative_l2,
            "rms": m.relative_l2 * norm / np.sqrt(count),
            "max": m.max_abs,
            "percentiles": {"50": m.p50, "90": m.p90, "99": m.p99},
            "divergenceFdMax": m.divergence_max,
            "divergenceFdMean": m.divergence_mean,
        }
    return out


def error_metrics(got, want) -> dict:
    err = np.linalg.norm(got - want, axis=1)
    return {
        "relativeL2": float(np.linalg.norm(got - want) / max(np.linalg.norm(want), 1e-300)),
        "rms": float(np.sqrt(np.mean(err**2))),
        "max": float(err.max()),
        "percentiles": {str(p): float(np.percentile(err, p)) for p in PERCENTILES},
    }


def projection_report(
    data: GridField,
    fit: FitResult,
    sigma,
    spacing,
    options,
    elapsed,
    stored: StoredFit,
    recon,
    exact_recon=None,
) -> dict:
    """The report of a fit stored as ``stored``; ``recon`` is the stored field on the data's
    grid, ``exact_recon`` the fit's own (before rounding to float16), when it differs."""
    f = stored.field
    v = data.values()
    recon_field = GridField(recon, data.grid.bounds_min, data.grid.bounds_max)
    d = data.dim
    per_particle = (
        d + d + 1 + (d * d if options.order == 1 else 0)
    )  # position, momentum, sigma (+ mu)
    floats = f.n * per_particle
    grid_bytes = raw_bytes(data.grid.resolution, d)
    file_bytes = len(stored.data)
    div_in = np.abs(data.divergence())
    div_fd = np.abs(recon_field.divergence())
    check_points = divergence_check_points(data)
    div_analytic = np.abs(f.divergence(check_points))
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
            "outputAnalyticSamples": int(len(check_points)),
            "outputFdMax": float(div_fd.max()),
            "outputFdMean": float(div_fd.mean()),
        },
        "bytes": {
            "jetz": file_bytes,
            "raw": grid_bytes,
            "sceneJson": scene_bytes,
            "particleFloat32": floats * 4,
            "gridFloat32": grid_bytes,
        },
        "compressionRatio": grid_bytes / file_bytes,
        "storage": {
            "format": "jetz",
            "layout": stored.particles.layout,
            "precision": stored.written.precision,
            "mantissaBits": stored.written.mantissa_bits,
            "errors": stored.written.errors,
            "addedRelativeL2": (
                0.0
                if exact_recon is None
                else float(np.linalg.norm(recon - exact_recon) / max(np.linalg.norm(v), 1e-300))
            ),
        },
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
        **comparison(data, recon, file_bytes, divergence_free=f.a == 1.0),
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
