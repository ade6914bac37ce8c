"""A fit whose .jetz file is R:1 against the raw float32 samples, with the least held-out error
the budget allows.

Notes
-----
The budget is ``raw_bytes(resolution, d) / R``.  The layout is a lattice (implicit positions:
only momenta, and the matrix momenta of 1-jets, are arrays), so the particle count follows
from the bytes (``formats.jetz.jetz_size``; the deflated file is smaller by a factor
measured on the best fit of the sigma sweep, ``COMPRESSIBILITY`` without one).  Each candidate
order gets the largest lattice of the box's aspect that fits; its sigma comes from the held-out
sweep (``sigma_sweep``); 1-jets (d^2 - 1 more numbers per particle, so fewer particles) are kept
only when their best held-out error beats the 0-jets'.  The final fit runs on every sample,
on a lattice sized a little past the budget (``FULL_BOX_DEFLATE``); a float32 file past the
budget has its mantissas rounded until it fits (at 20 bits each value changes by at most
5e-7 of itself; the report measures the error this adds to the field).  A file still outside
``SIZE_TOLERANCE`` of the budget is fitted again at the count its measured factor gives, at
most ``MAX_FITS`` fits in all.
"""

from __future__ import annotations

import io
import itertools
import math
import zipfile
from collections.abc import Callable
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from jetsolve.field.grid_field import GridField
from jetsolve.fit.baselines import raw_bytes
from jetsolve.fit.jetz_io import store_fit
from jetsolve.fit.projection import ProjectionResult, layout_positions, project
from jetsolve.fit.projection_options import ProjectionOptions, default_spacing
from jetsolve.fit.side_process import SideProcess, SideProcessLost, can_spawn
from jetsolve.fit.sigma_sweep import sigma_sweep
from jetsolve.formats.jetz import jetz_size

__all__ = [
    "ANISOTROPY",
    "COMPRESSIBILITY",
    "MAX_ANISOTROPY",
    "MAX_FITS",
    "FULL_BOX_DEFLATE",
    "SIDE_PROCESS_MIN_SAMPLES",
    "SIZE_TOLERANCE",
    "FileModel",
    "OrderTrial",
    "RatioFit",
    "guessed_model",
    "lattice_for_bytes",
    "measured_model",
    "predicted_bytes",
    "project_to_ratio",
]

#: Deflated bytes of a fit's arrays per raw byte before one is measured (byte-shuffled float32
#: momenta of smooth fields deflate to about 0.86-0.89, float16 to 0.90-0.95).
COMPRESSIBILITY = {"float32": 0.88, "float16": 0.93}
#: The written file is within this fraction of the budget; the final fit runs at most
#: MAX_FITS times to get there (each at the count the previous file's deflate factor gives).
SIZE_TOLERANCE = 0.05
MAX_FITS = 3
#: The final lattice is sized for a file this much smaller than the sweep's deflate factor
#: predicts: a whole box deflates better than its most energetic half (quiet regions: 0.80
#: against 0.88 on a 3D plume), and a file that comes out larger has its mantissas rounded
#: to the budget (``jetz_io.store_fit``), where one that comes out smaller needs another fit.
FULL_BOX_DEFLATE = 0.9
#: Largest ratio of a lattice's spacings along two axes, and the most it may reach on small
#: lattices (a few particles per axis) that would miss the budget otherwise.
ANISOTROPY = 1.1
MAX_ANISOTROPY = 1.5
#: Fewest samples for which ``cores`` > 1 sweeps an order in a side process: below it the
#: spawn (an interpreter and jetsolve's imports) costs more than the sweep it takes over
#: (bench/bench_ratio_cores.py).
SIDE_PROCESS_MIN_SAMPLES = 12_000
#: A header deflates to about this fraction of its length.
_HEADER_DEFLATE = 0.6


class OrderTrial(NamedTuple):
    """One candidate order: its lattice, the sweep's best sigma and held-out error, and the
    particles of that best fit (None without a sweep)."""

    order: int
    counts: tuple
    sigma: float
    holdout_error: float
    sweep: tuple
    best_field: object = None


class RatioFit(NamedTuple):
    """The chosen fit, the budget and what was tried."""

    result: ProjectionResult
    budget: int
    trials: tuple
    fits: int


def _data_bytes(n: int, d: int, order: int, precision: str) -> int:
    per = d + (d * d - 1 if order == 1 else 0)
    return n * per * (4 if precision == "float32" else 2)


class FileModel(NamedTuple):
    """Bytes of a deflated .jetz file: ``fixed`` (zip structure and the deflated header) plus
    ``compressibility`` times the raw bytes of its arrays."""

    fixed: float
    compressibility: float


def guessed_model(d: int, order: int, precision: str, metadata) -> FileModel:
    """Before any file is written: the header deflated to about ``_HEADER_DEFLATE`` of its
    length, the arrays to ``COMPRESSIBILITY``."""
    n = 1000
    whole = jetz_size(n, d, order, "lattice", precision, metadata=metadata)
    return FileModel(
        _HEADER_DEFLATE * (whole - _data_bytes(n, d, order, precision)), COMPRESSIBILITY[precision]
    )


def measured_model(data: bytes) -> FileModel:
    """The model of a written file, from its zip directory: exact for that file."""
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        arrays = [i for i in zf.infolist() if i.filename != "header.json"]
        raw = sum(i.file_size for i in arrays)
        packed = sum(i.compress_size for i in arrays)
    return FileModel(len(data) - packed, packed / raw if raw else 1.0)


def predicted_bytes(n: int, d: int, order: int, precision: str, model: FileModel) -> float:
    """The deflated file of n lattice particles under ``model``."""
    return model.fixed + model.compressibility * _data_bytes(n, d, order, precision)


def lattice_for_bytes(bounds_min, bounds_max, order: int, precision: str, budget: float, model):
    """Particles per axis of the largest lattice of about the box's aspect within ``budget``
    bytes (``model``: a FileModel), or None when not even one particle fits.

    Spacings along two axes differ by at most ``ANISOTROPY``, more only when small lattices
    would otherwise miss the budget by more than the size tolerance.
    """
    lo, hi = np.asarray(bounds_min, float), np.asarray(bounds_max, float)
    d = lo.size
    extent = hi - lo

    def fits(n: int) -> bool:
        return predicted_bytes(n, d, order, precision, model) <= budget

    if not fits(1):
        return None
    top = 1
    while fits(top * 2):
        top *= 2
    hi_n = top * 2
    while hi_n - top > 1:  # the most particles that fit, ignoring the lattice's shape
        mid = (top + hi_n) // 2
        top, hi_n = (mid, hi_n) if fits(mid) else (top, mid)
    h0 = (float(np.prod(extent)) / top) ** (1.0 / d)
    candidates = {}
    for scale in np.linspace(0.95, 1.6, 66):  # lattices near the ideal spacing
        base = [max(1, math.floor(e / (h0 * scale) + 0.5)) for e in extent]
        for step in itertools.product((-1, 0, 1), repeat=d):
            counts = tuple(max(1, b + s) for b, s in zip(base, step))
            if math.prod(counts) <= top:
                spacing = extent / np.array(counts)
                candidates[counts] = float(spacing.max() / spacing.min())
    if not candidates:
        return None

    def fullest(limit: float):
        ok = [(math.prod(c), -a, c) for c, a in candidates.items() if a <= limit]
        return max(ok)[2] if ok else None

    best = fullest(ANISOTROPY)
    if best is None or math.prod(best) < (1.0 - SIZE_TOLERANCE / 2) * top:
        wider = fullest(MAX_ANISOTROPY)
        if wider is not None and (best is None or math.prod(wider) > math.prod(best)):
            best = wider
    return best


def _trial(data, options, order, counts, *, should_stop, progress) -> OrderTrial:
    opts = replace(options, layout="grid", counts=counts, order=order, particles=None)
    spacing = default_spacing(data.grid, opts)
    if options.sigma is not None:
        return OrderTrial(order, counts, float(options.sigma), float("nan"), ())
    positions = layout_positions(data, opts, spacing)
    fields = []
    sweep = sigma_sweep(
        data, positions, spacing, opts, should_stop=should_stop, progress=progress, fields=fields
    )
    k = min(range(len(sweep)), key=lambda i: sweep[i].holdout_error)
    return OrderTrial(order, counts, sweep[k].sigma, sweep[k].holdout_error, sweep, fields[k])


def _run_trials(data, options, plans, should_stop, progress) -> list:
    """The trials of ``plans`` ((order, counts) each), in order; with ``options.cores`` > 1,
    sweeps to run and at least ``SIDE_PROCESS_MIN_SAMPLES`` samples, the last one in a side
    process while this one runs the others, each on one core (a sweep is one BLAS thread's
    work: ``side_process``).  A side process that dies has its trial run here instead."""
    fractions = [0.0] * len(plans)

    def report(k: int, f: float) -> None:
        fractions[k] = f
        progress(sum(fractions) / len(plans))

    def here(k: int) -> OrderTrial:
        return _trial(
            data, options, *plans[k], should_stop=should_stop, progress=lambda f: report(k, f)
        )

    side = None
    large = math.prod(data.grid.resolution) >= SIDE_PROCESS_MIN_SAMPLES
    if options.cores > 1 and len(plans) > 1 and options.sigma is None and large and can_spawn():
        options = replace(options, cores=1)
        side = SideProcess(_trial, (data, options, *plans[-1]))
    last = len(plans) - 1
    try:
        trials = [here(k) for k in range(last if side is not None else len(plans))]
        if side is not None:
            try:
                trials.append(side.result(should_stop, lambda f: report(last, f)))
            except SideProcessLost:
                trials.append(here(last))
            side = None
    finally:
        if side is not None:
            side.cancel()
    return trials


def project_to_ratio(
    data: GridField,
    ratio: float,
    options: ProjectionOptions = ProjectionOptions(),
    *,
    orders=(0, 1),
    metadata: dict | None = None,
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> RatioFit:
    """Fit ``data`` so that its .jetz file is ``ratio``:1 (module notes).

    ``options`` gives the ridge, seed, hold-out fraction, method, precision and, when set,
    the sigma (no sweep: with several orders, the 0-jets are kept) and the cores to use
    (more than one: the orders' sweeps side by side, the final fit's products on threads).
    Raises ValueError when the budget holds no particle.
    """
    if not ratio > 1:
        raise ValueError(f"the ratio must be > 1, got {ratio}")
    say = progress or (lambda _f: None)
    d = data.dim
    budget = raw_bytes(data.grid.resolution, d) / ratio
    precision = options.precision
    lo, hi = data.grid.bounds_min, data.grid.bounds_max
    meta = dict(metadata or {})
    header_meta = {**meta, "bounds": {"min": lo.tolist(), "max": hi.tolist()}}
    plans = []
    for order in tuple(orders):
        model = guessed_model(d, order, precision, header_meta)
        counts = lattice_for_bytes(lo, hi, order, precision, budget, model)
        if counts is not None:
            plans.append((order, counts))
    trials = _run_trials(data, options, plans, should_stop, progress=lambda f: say(0.5 * f))
    if not trials:
        raise ValueError(
            f"{budget:.0f} bytes ({ratio:g}:1 of the raw samples) hold no particle file"
        )
    chosen = min(trials, key=lambda t: (np.nan_to_num(t.holdout_error, nan=np.inf), t.order))
    if options.sigma is not None:
        chosen = next(t for t in trials if t.order == min(orders))
    model = guessed_model(d, chosen.order, precision, header_meta)
    if chosen.best_field is not None:
        # the deflate factor of the best sweep fit's arrays: the final fit's are alike
        sample = store_fit(chosen.best_field, precision=precision).data
        model = model._replace(compressibility=measured_model(sample).compressibility)
    if precision == "float32":
        model = model._replace(compressibility=FULL_BOX_DEFLATE * model.compressibility)
    counts = lattice_for_bytes(lo, hi, chosen.order, precision, budget, model) or chosen.counts
    results, fits = [], 0
    while True:
        opts = replace(
            options,
            layout="grid",
            counts=counts,
            order=chosen.order,
            sigma=chosen.sigma,
            particles=None,
            max_bytes=int(budget),
        )
        result = project(
            data,
            opts,
            progress=lambda f: say(0.5 + 0.5 * f),
            should_stop=should_stop,
            metadata=meta,
        )
        fits += 1
        results.append(result)
        if abs(len(result.jetz) / budget - 1.0) <= SIZE_TOLERANCE or fits == MAX_FITS:
            break
        again = lattice_for_bytes(
            lo, hi, chosen.order, precision, budget, measured_model(result.jetz)
        )
        if again is None or again == counts:
            break
        counts = again
    result = min(results, key=lambda r: abs(len(r.jetz) / budget - 1.0))
    report = dict(result.report)
    report["ratio"] = {
        "target": float(ratio),
        "budget": int(budget),
        "file": len(result.jetz),
        "achieved": raw_bytes(data.grid.resolution, d) / len(result.jetz),
        "fits": fits,
        "orders": [
            {
                "order": t.order,
                "counts": list(t.counts),
                "particles": math.prod(t.counts),
                "sigma": t.sigma,
                "holdoutError": t.holdout_error,
            }
            for t in trials
        ],
        "chosenOrder": chosen.order,
        "mantissaBits": result.report["storage"]["mantissaBits"],
    }
    final = replace(result, report=report, sweep=chosen.sweep or result.sweep)
    return RatioFit(final, int(budget), tuple(trials), fits)
