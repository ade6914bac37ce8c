"""What a particle fit is up against: the same velocity grid stored naively in the same bytes.

Three baselines at a byte budget B: the grid resampled to the finest coarser grid whose float32
samples fit in B and interpolated back (linear and cubic splines), and zfp in fixed-rate mode at
the highest rate whose compressed components fit in B.  Each is measured on exactly the samples
given, with the same numbers as the particle fit (:func:`particle_entry`), and :func:`verdict`
says in one line who keeps the least error at that size.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import zfpy
from scipy.ndimage import zoom

from jetsolve.field.grid_field import GridField
from jetsolve.formats.divergence import divergence

__all__ = [
    "METHODS",
    "BudgetTooSmall",
    "ErrorMetrics",
    "Baseline",
    "raw_bytes",
    "error_metrics",
    "resample_shape",
    "resample_baseline",
    "zfp_baseline",
    "compare_baselines",
    "grid_baselines",
    "particle_entry",
    "verdict",
]

#: The baselines :func:`compare_baselines` computes, in its order.
METHODS = ("linear resample", "cubic resample", "zfp")
FLOAT32_BYTES = 4
# zfp's fewest bits per block of float32 (a sign and the 8 exponent bits); zfpy 1.0.1 corrupts
# memory below it, so no rate under 9 / 4^d is ever asked for.
_ZFP_MIN_BITS = 9
_ZFP_MAX_RATE = 32  # bits per value: float32 itself, near-lossless
# A fixed-rate zfp stream: a 96-bit header, then bits per block, padded to 64-bit words.
_ZFP_HEADER_BITS = 96
_TIE = 1.05  # error ratios closer to 1 than this count as a tie in the verdict


class BudgetTooSmall(ValueError):
    """The byte budget cannot hold even the coarsest version of a baseline."""


class ErrorMetrics(NamedTuple):
    """How far a reconstruction is from the given samples, and its divergence.

    relative_l2 is ||v_hat - v|| / ||v|| over every sample and component, max_abs the largest
    component error, p50/p90/p99 percentiles of the per-sample error magnitude |v_hat - v|,
    divergence_mean/max the mean and max |div v_hat| by finite differences.
    """

    relative_l2: float
    max_abs: float
    p50: float
    p90: float
    p99: float
    divergence_mean: float
    divergence_max: float


class Baseline(NamedTuple):
    """One way of storing the grid: its name, the bytes it really takes, its setting
    ({"resolution": [...]} of a resample, {"rate": bits per value} of zfp) and its errors."""

    method: str
    nbytes: int
    setting: dict
    metrics: ErrorMetrics

    def as_dict(self) -> dict:
        return {
            "method": self.method,
            "bytes": self.nbytes,
            **self.setting,
            **self.metrics._asdict(),
        }


def _grid(velocity, spacing) -> tuple[np.ndarray, np.ndarray]:
    v = np.asarray(velocity, dtype=np.float64)
    h = np.asarray(spacing, dtype=np.float64)
    d = v.shape[-1] if v.ndim else 0
    if d not in (2, 3) or v.ndim != d + 1 or h.shape != (d,):
        raise ValueError(
            f"velocity must have shape (*resolution, d) with d = 2 or 3 = len(spacing), "
            f"got {v.shape} and spacing {h.shape}"
        )
    if not np.all(np.isfinite(v)):
        raise ValueError("velocity contains NaN or Inf")
    return v, h


def raw_bytes(resolution, dim: int) -> int:
    """The raw float32 samples of a grid: prod(resolution) * d * 4, the ratio's numerator."""
    return math.prod(int(r) for r in resolution) * dim * FLOAT32_BYTES


def error_metrics(approx, velocity, spacing) -> ErrorMetrics:
    """The errors of ``approx`` against ``velocity``, both (*resolution, d), and div approx."""
    v, h = _grid(velocity, spacing)
    got = np.asarray(approx, dtype=np.float64)
    if got.shape != v.shape:
        raise ValueError(f"approximation has shape {got.shape}, the samples {v.shape}")
    diff = got - v
    norm = float(np.linalg.norm(v))
    magnitude = np.sqrt((diff**2).sum(axis=-1)).ravel()
    p50, p90, p99 = (float(x) for x in np.percentile(magnitude, [50, 90, 99]))
    div = np.abs(divergence(got, h))
    return ErrorMetrics(
        relative_l2=float(np.linalg.norm(diff)) / norm if norm > 0 else float(np.linalg.norm(diff)),
        max_abs=float(np.abs(diff).max()),
        p50=p50,
        p90=p90,
        p99=p99,
        divergence_mean=float(div.mean()),
        divergence_max=float(div.max()),
    )


def resample_shape(resolution, dim: int, budget: int) -> tuple:
    """The coarser grid whose float32 samples fit in ``budget`` bytes, as close to the aspect
    ratio of ``resolution`` as whole counts allow, with as many samples as fit."""
    res = np.array([int(r) for r in resolution])
    per_sample = dim * FLOAT32_BYTES
    if budget < per_sample:
        raise BudgetTooSmall(
            f"{budget} bytes hold no resampled grid: one sample takes {per_sample}"
        )
    if raw_bytes(res, dim) <= budget:
        return tuple(int(r) for r in res)
    factor = (raw_bytes(res, dim) / budget) ** (1.0 / dim)
    shape = np.maximum(1, np.floor(res / factor)).astype(int)
    while True:  # grow the axis furthest below the aspect ratio while the budget allows
        grown = False
        for k in np.argsort(shape / res, kind="stable"):
            trial = shape.copy()
            trial[k] += 1
            if trial[k] <= res[k] and int(np.prod(trial)) * per_sample <= budget:
                shape, grown = trial, True
                break
        if not grown:
            return tuple(int(s) for s in shape)


def _resample(component: np.ndarray, shape, order: int) -> np.ndarray:
    """Cell-centred ``component`` interpolated at the cell centres of a grid of ``shape`` over
    the same box (grid_mode: sample i of n sits at (i + 0.5) / n), clamped at the faces."""
    factors = [m / n for m, n in zip(shape, component.shape)]
    return zoom(component, factors, order=order, mode="nearest", grid_mode=True)


def resample_baseline(velocity, spacing, budget: int, order: int) -> Baseline:
    """Downsample to :func:`resample_shape` and back with splines of ``order`` (1 or 3).

    The coarse samples are rounded to float32, the bytes they take.
    """
    if order not in (1, 3):
        raise ValueError(f"order must be 1 (linear) or 3 (cubic), got {order}")
    v, h = _grid(velocity, spacing)
    *res, d = v.shape
    shape = resample_shape(res, d, budget)
    back = np.empty_like(v)
    for k in range(d):
        coarse = _resample(v[..., k], shape, order).astype(np.float32).astype(np.float64)
        back[..., k] = _resample(coarse, res, order)
    name = METHODS[0] if order == 1 else METHODS[1]
    nbytes = raw_bytes(shape, d)
    return Baseline(name, nbytes, {"resolution": list(shape)}, error_metrics(back, v, h))


def zfp_baseline(velocity, spacing, budget: int) -> Baseline:
    """zfp fixed-rate on each float32 component, at the most bits per value that fit.

    The rate is predicted from zfp's stream layout, then settled on the real compressed
    lengths, which are what ``nbytes`` counts (each stream with its own zfp header).
    """
    v, h = _grid(velocity, spacing)
    d = v.shape[-1]
    parts = [np.ascontiguousarray(v[..., k], dtype=np.float32) for k in range(d)]
    block = 4**d
    lo, hi = _ZFP_MIN_BITS, _ZFP_MAX_RATE * block

    def compressed(bits: int) -> list[bytes]:
        return [zfpy.compress_numpy(p, rate=bits / block) for p in parts]

    def fits(bits: int) -> bool:
        return sum(len(s) for s in compressed(bits)) <= budget

    if not fits(lo):
        least = sum(len(s) for s in compressed(lo))
        raise BudgetTooSmall(
            f"{budget} bytes hold no zfp stream of this grid, the least is {least}"
        )
    words = budget // (8 * d)  # 64-bit words per component stream, all of the same shape
    blocks = math.prod(math.ceil(n / 4) for n in parts[0].shape)
    guess = min(hi, max(lo, (64 * words - _ZFP_HEADER_BITS) // blocks))
    # the largest bits that fit lies in [lo, top): probe the prediction first, then bisect
    top = hi + 1
    for probe in (guess, guess + 1):
        if lo < probe < top:
            lo, top = (probe, top) if fits(probe) else (lo, probe)
    while top - lo > 1:
        mid = (lo + top) // 2
        lo, top = (mid, top) if fits(mid) else (lo, mid)
    streams = compressed(lo)
    back = np.stack([zfpy.decompress_numpy(s).astype(np.float64) for s in streams], axis=-1)
    nbytes = sum(len(s) for s in streams)
    return Baseline(METHODS[2], nbytes, {"rate": lo / block}, error_metrics(back, v, h))


def compare_baselines(velocity, spacing, budget: int) -> list[Baseline]:
    """The baselines of :data:`METHODS` that fit in ``budget`` bytes, in that order."""
    out = []
    for make in (
        lambda: resample_baseline(velocity, spacing, budget, 1),
        lambda: resample_baseline(velocity, spacing, budget, 3),
        lambda: zfp_baseline(velocity, spacing, budget),
    ):
        try:
            out.append(make())
        except BudgetTooSmall:
            continue
    return out


def grid_baselines(data: GridField, budget: int) -> list[Baseline]:
    """The baselines of a :class:`GridField`: its own samples, exactly what a fit reads."""
    return compare_baselines(data.velocity, data.grid.spacing, budget)


def particle_entry(samples, velocity, spacing, nbytes: int) -> Baseline:
    """The particle fit as an entry of the comparison: its field sampled on the same grid,
    (*resolution, d), and the bytes of its file."""
    return Baseline("particles", int(nbytes), {}, error_metrics(samples, velocity, spacing))


def _size(nbytes: int) -> str:
    for unit, scale in (("MB", 1e6), ("kB", 1e3)):
        if nbytes >= scale:
            return f"{nbytes / scale:.1f} {unit}"
    return f"{nbytes} B"


def _times(x: float) -> str:
    return f"{x:.0f}x" if x >= 10 else f"{x:.1f}x"


def _percent(x: float) -> str:
    return f"{100 * x:.2g}%"


def _name(method: str) -> str:
    return method if method == "zfp" else f"the {method}"


def _against(base: Baseline, particles: Baseline) -> str:
    """How ``base`` compares with the particles, in words from the two errors."""
    b, p = base.metrics.relative_l2, particles.metrics.relative_l2
    name = _name(base.method)
    if b == p or (p > 0 and 1 / _TIE < b / p < _TIE):
        return f"{name} matches the particles"
    if p == 0:
        return f"{name} loses {_percent(b)} where the particles are exact"
    if b == 0:
        return f"{name} is exact where the particles lose {_percent(p)}"
    if b > p:
        return f"{name} loses {_times(b / p)} more than the particles"
    return f"{name} keeps {_times(p / b)} less error than the particles"


def verdict(
    particles: Baseline, baselines: Sequence[Baseline], *, divergence_free: bool = False
) -> str:
    """One line in plain words: who keeps the least error at this size, and by how much.

    Written from the numbers: the entry of least relative L2 error leads, every other baseline
    is compared with the particles.  ``divergence_free`` says whether the particle field is
    exactly divergence-free (a = 1), which no baseline is; the particle field is editable.
    """
    ranked = sorted([particles, *baselines], key=lambda e: e.metrics.relative_l2)
    best, p = ranked[0], particles.metrics
    if best is particles:
        lead = f"the particles keep the least error at {_size(particles.nbytes)}"
        lead += f" ({_percent(p.relative_l2)} relative L2)"
    else:
        lead = f"{_against(best, particles)}: the least error at this size"
        lead += f" ({_percent(best.metrics.relative_l2)} against {_percent(p.relative_l2)}"
        lead += f" relative L2 in {_size(best.nbytes)} against {_size(particles.nbytes)})"
    others = [_against(b, particles) for b in ranked[1:] if b is not particles]
    nature = "exactly divergence-free and editable" if divergence_free else "editable"
    text = "; ".join([lead, *others, f"the particle field is {nature}"])
    return (text[0].upper() + text[1:] if text.startswith("the ") else text) + "."
