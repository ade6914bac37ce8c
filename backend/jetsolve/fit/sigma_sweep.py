"""The choice of sigma: fits at several sigma / spacing ratios, ranked on held-out samples.

Every fit of a sweep is solved to its optimum like the final fit (each row says whether it
converged).  The held-out samples are a regular sub-grid (every k-th sample along each axis,
k set by ``ProjectionOptions.holdout``, offsets by the seed): isolated samples whose
neighbours all stay in the fit, as a random choice would be, and weights that the lattice
route takes (``lattice_normal.weight_terms``).  Iterative sweeps (large inputs) run on the most
energetic half-box of inputs past ``SWEEP_CROP_SAMPLES`` samples (``sweep_crop``) and stop
at the first rise of the held-out error (wider kernels cost ratio^d more).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from jetsolve.field.grid_field import GridField
from jetsolve.field.jet_field import JetField
from jetsolve.fit.grid_fit import route
from jetsolve.fit.projection_options import ProjectionOptions, fit_with_options

__all__ = [
    "SIGMA_RATIOS",
    "SWEEP_PATIENCE",
    "SWEEP_MISFIT_TOL",
    "SWEEP_CROP_SAMPLES",
    "SweepRow",
    "best_local_sigma",
    "holdout_weights",
    "local_sigma",
    "sigma_sweep",
    "sweep_crop",
    "uses_matrix_free",
]

#: sigma / spacing ratios tried by the automatic choice and the sweep.  Lattice fits of
#: smooth simulation fields have their least held-out error near 1.2-1.5, where the error
#: changes fastest: hence the step of 1.25 there (a sweep stops at the first rise, so it
#: usually costs no extra fit).
SIGMA_RATIOS = (0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0)
#: Iterative sweeps stop once the held-out error has risen for SWEEP_PATIENCE ratios in a row
#: (larger ratios cost ratio^d times more).
SWEEP_PATIENCE = 1
#: The sweep's fits stop once their misfit is within this of its optimum (estimated, relative
#: to |r|^2: |r| within about 0.5 %), the final fit at ``ProjectionOptions.misfit_tol``: held-out
#: errors of neighbouring sigmas differ by far more.
SWEEP_MISFIT_TOL = 1e-2
#: Iterative sweeps on inputs with more samples than this (per dimension) run on the sub-box
#: with half the extent per axis that holds the most kinetic energy (and the particles in
#: it): sigma / h is chosen where the field is, at 1/2^d of the cost.  2D fits are cheap
#: enough to sweep on every sample of common sizes.
SWEEP_CROP_SAMPLES = {2: 300_000, 3: 40_000}


@dataclass(frozen=True)
class SweepRow:
    sigma: float
    ratio: float
    holdout_error: float
    train_error: float
    condition: float
    converged: bool = True
    iterations: int = 0
    method: str = ""


def holdout_weights(resolution, fraction: float, seed: int) -> np.ndarray:
    """0/1 weights of the samples a sweep fits: the sub-grid of every k-th sample along each
    axis held out (offsets from ``seed``), k^-d as close to ``fraction`` as whole k allow."""
    res = tuple(int(r) for r in resolution)
    d = len(res)
    k = max(2, int(round(fraction ** (-1.0 / d))))
    rng = np.random.default_rng(seed)
    held = np.ones(())
    for n in res:
        axis = ((np.arange(n) + int(rng.integers(k))) % k == 0).astype(float)
        held = np.multiply.outer(held, axis)
    return 1.0 - held.reshape(-1)


def _split(resolution, fraction: float, seed: int):
    w = holdout_weights(resolution, fraction, seed)
    return w, np.flatnonzero(w > 0), np.flatnonzero(w == 0)


def _relative_error(field: JetField, x, v) -> float:
    return float(np.linalg.norm(field.velocity(x) - v) / max(np.linalg.norm(v), 1e-300))


def sigma_sweep(
    data: GridField,
    positions,
    spacing: float,
    options: ProjectionOptions,
    ratios=SIGMA_RATIOS,
    should_stop=None,
    progress=None,
    fields=None,
):
    """Held-out error and condition estimate of fits at sigma = ratio * spacing.

    ``progress(f)`` is told the fraction of the ratios done (f in [0, 1]; a sweep that stops
    early on a rising error jumps to 1).  ``fields``, a list, receives each fit's particles
    (a JetField) in the order of the rows.
    """
    if uses_matrix_free(data, positions, ratios[0] * spacing, options):
        data, positions = sweep_crop(data, positions, spacing)
    x, v = data.points(), data.values()
    weights, train, held = _split(data.grid.resolution, options.holdout, options.seed)
    rows = []
    rising = 0
    say = progress or (lambda _f: None)
    for k, ratio in enumerate(ratios):
        sigma = ratio * spacing
        within = lambda f, k=k: say((k + f) / len(ratios))  # noqa: E731 - this ratio's share of the bar
        fit = fit_with_options(
            data,
            positions,
            sigma,
            options,
            weights=weights,
            misfit_tol=max(options.misfit_tol, SWEEP_MISFIT_TOL),
            progress=within,
            should_stop=should_stop,
        )
        if fields is not None:
            fields.append(fit.field)
        say((k + 1) / len(ratios))
        rows.append(
            SweepRow(
                sigma,
                ratio,
                _relative_error(fit.field, x[held], v[held]),
                _relative_error(fit.field, x[train], v[train]),
                fit.condition,
                bool(fit.converged),
                int(fit.iterations),
                fit.method,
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

    Unchanged when the input has at most ``SWEEP_CROP_SAMPLES[d]`` samples.  Particles within
    half a spacing outside the box are kept (they reach its samples).
    """
    res = np.array(data.grid.resolution)
    if int(np.prod(res)) <= SWEEP_CROP_SAMPLES[data.dim]:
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


def uses_matrix_free(data: GridField, positions, sigma, options: ProjectionOptions) -> bool:
    """Whether ``fit_grid`` would take an iterative route for this fit."""
    return route(data.grid, positions, sigma, options.order, method=options.method) != "sparse"


def local_sigma(positions, ratio: float, spacing: float) -> np.ndarray:
    """Per-particle sigma = ratio * distance to the nearest neighbour.

    The distance is clipped to [0.25 spacing, spacing].
    """
    if positions.shape[0] < 2:
        return np.full(positions.shape[0], ratio * spacing)
    dist = cKDTree(positions).query(positions, k=2)[0][:, 1]
    return ratio * np.clip(dist, 0.25 * spacing, spacing)


def best_local_sigma(
    data: GridField, positions, spacing, options: ProjectionOptions, should_stop=None
):
    full_positions = positions
    if uses_matrix_free(data, positions, local_sigma(positions, SIGMA_RATIOS[0], spacing), options):
        data, positions = sweep_crop(data, positions, spacing)
    x, v = data.points(), data.values()
    weights, _train, held = _split(data.grid.resolution, options.holdout, options.seed)
    best = None
    for ratio in SIGMA_RATIOS:
        sigma = local_sigma(positions, ratio, spacing)
        iterative = uses_matrix_free(data, positions, sigma, options)
        fit = fit_with_options(
            data,
            positions,
            sigma,
            options,
            weights=weights,
            misfit_tol=max(options.misfit_tol, SWEEP_MISFIT_TOL),
            should_stop=should_stop,
        )
        err = _relative_error(fit.field, x[held], v[held])
        if best is None or err < best[0]:
            best = (err, ratio)
        elif iterative and err > best[0]:
            break  # as in sigma_sweep: wider kernels cost more and the error has started rising
    return local_sigma(full_positions, best[1], spacing)
