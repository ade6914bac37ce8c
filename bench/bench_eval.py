"""Benchmark of JetField evaluation: pair evaluations per second against the machine's FLOP rate.

1000 3D 1-jets, uniform in a box of side 20 sigma (seed 0, p ~ N(0, 1),
trace-free mu ~ N(0, 1)), sigma = 1, evaluated on cell-centred 64^3 and
128^3 grids covering the box, with the default truncation (tol = 1e-9, cut
at ~5.46 sigma), for the velocity path (``JetField.velocity``) and the
velocity + gradient path (``JetField.velocity_and_gradient``), on both
JetField backends (the numpy reference and numba).

Baseline (``baseline.dense_field``): every point-particle pair through
``kernel_jet`` (full K, dK, ddK tensors) and einsum contractions, timed on a
subset of the grid points and scaled to the whole grid (its cost is exactly
linear in the number of points).  A second table times dense sums (no
truncation: ``JetField(..., tol=0)``) against the same baseline.

Run: ``.venv/bin/python bench/bench_eval.py [--quick] [--profile] [--full-limit S]``.
"""

from __future__ import annotations

# common first: it applies --blas-threads before numpy is loaded.
from common import (  # isort: skip
    field_backends,
    fmt_count,
    fmt_ratio,
    fmt_sci,
    fmt_time,
    load_line,
    machine_header,
    make_field,
    markdown_table,
    matmul_gflops,
    parser,
    profile_call,
    random_jets,
    time_fraction,
    timed,
    warm_up_backends,
)

import time

import numpy as np
from baseline import dense_field
from flops import fast_pair_flops, pair_flops
from scipy.spatial import cKDTree

from jetsolve.field.sampling import GridSpec

N_PARTICLES = 1000
BOX = 20.0
SIGMA = 1.0
#: Pairs the baseline (kernel_jet) is timed on, per path (with_gradient).
BASELINE_PAIRS = {False: 1_000_000, True: 200_000}
#: Pairs a dense jetsolve evaluation (tol=0) is timed on, per backend and path.
DENSE_PAIRS = {
    "numpy": {False: 4_000_000, True: 2_000_000},
    "numba": {False: 200_000_000, True: 50_000_000},
}
#: When a grid is too slow to run in full, time about this many seconds of its planes.
SLAB_TARGET = 20.0
PATHS = ((False, "velocity"), (True, "velocity + gradient"))


def evaluate(field, points, with_gradient: bool):
    if with_gradient:
        s = field.velocity_and_gradient(points)
        return s.velocity, s.gradient
    return field.velocity(points), None


def _relative_difference(ours, theirs) -> float:
    return float(np.abs(ours - theirs).max() / np.abs(theirs).max())


def subset_index(m: int, count: int) -> np.ndarray:
    """About ``count`` indices spread over range(m) (a fixed stride)."""
    step = max(1, m // max(1, count))
    return np.arange(0, m, step)[:count]


def subset(points: np.ndarray, count: int) -> np.ndarray:
    return points[subset_index(points.shape[0], count)]


class FlopTable:
    """Flops per pair for each backend and path (see bench/flops.py)."""

    def __init__(self):
        self.counts = {}
        for one in (False, True):
            for g in (False, True):
                self.counts["numpy", one, g] = pair_flops(3, one, g)
                fast = fast_pair_flops(one, g)
                if fast is not None:
                    self.counts["numba", one, g] = fast

    def total(self, backend, one_jets, with_gradient):
        c = self.counts.get((backend, one_jets, with_gradient))
        return None if c is None else c.total

    def describe(self) -> str:
        parts = []
        for (backend, one, g), c in self.counts.items():
            path = "velocity + gradient" if g else "velocity"
            parts.append(
                f"{backend} {'1' if one else '0'}-jet {path}: "
                f"{c.arithmetic} + {c.exp} exp"
                + (f" + {c.outside} outside" if c.outside else "")
                + f" = {c.total}"
            )
        return "; ".join(parts)


class _Fraction(float):
    """GFLOP/s waiting for the machine rate, measured after the runs (see ``_rescale``)."""


def _gflops_cells(flops, rate, _peak_unused=None):
    if flops is None:
        return ["-", "-", "-"]
    g = flops * rate / 1e9
    return [str(flops), f"{g:.2f}", _Fraction(g)]


def _rescale(row, peak: float):
    """Turn the pending GFLOP/s cells of a row into fractions of the matmul rate ``peak``."""
    return [f"{100 * c / peak:.2f}%" if isinstance(c, _Fraction) else c for c in row]


class Baseline:
    """Dense kernel_jet timings on a subset of a grid's middle x-plane, cached per (grid, path)."""

    def __init__(self):
        self.cache = {}

    def on(self, res, plane_points, q, p, mu, with_gradient):
        """(indices into the plane's points, seconds, (velocity, gradient)) of the baseline."""
        key = (res, with_gradient)
        if key not in self.cache:
            idx = subset_index(plane_points.shape[0], BASELINE_PAIRS[with_gradient] // q.shape[0])
            t = timed(
                lambda: dense_field(
                    plane_points[idx], q, p, mu, SIGMA, with_gradient=with_gradient
                ),
                1,
            )
            self.cache[key] = (idx, t.median, t.value)
        return self.cache[key]


def run_truncated(backend, res, with_gradient, full_limit, flops, peak, baseline):
    q, p, mu = random_jets(N_PARTICLES, 3, BOX, seed=0)
    field = make_field(q, p, mu, SIGMA, backend=backend)
    first = timed(
        lambda: evaluate(field, q[:64] + 0.1, with_gradient), 1
    ).median  # compile / cache load
    grid = GridSpec((res,) * 3, [0.0] * 3, [BOX] * 3)
    m = res**3
    middle = res // 2
    cutoff = float(field.cutoff_radius()[0])
    tree = cKDTree(q)
    pairs_total = int(tree.count_neighbors(cKDTree(grid.points()), cutoff))

    def job(planes):
        pts = grid.points(planes)
        c0 = time.process_time()
        t0 = time.perf_counter()
        values = evaluate(field, pts, with_gradient)
        # times the evaluation only, not building the points
        return time.perf_counter() - t0, time.process_time() - c0, planes, pts, values

    frac = time_fraction(job, res, full_limit, SLAB_TARGET, include=middle)
    t_eval, c_eval, planes, pts, (ours_v, ours_g) = frac.value
    seconds_full = t_eval * frac.total_units / frac.units.size
    cpu_full = c_eval * frac.total_units / frac.units.size
    rate = int(tree.count_neighbors(cKDTree(pts), cutoff)) / t_eval

    # The baseline on points of the middle plane, compared with the timed evaluation's values
    # there.
    plane = int(np.searchsorted(planes, middle))
    rows = slice(plane * res * res, (plane + 1) * res * res)
    idx, base_t, base_val = baseline.on(res, pts[rows], q, p, mu, with_gradient)
    base_full = base_t * m / idx.size
    diff = _relative_difference(ours_v[rows][idx], base_val[0])
    if with_gradient:
        diff = max(diff, _relative_difference(ours_g[rows][idx], base_val[1]))
    all_pairs = N_PARTICLES * m
    return [
        f"{res}^3", "velocity + gradient" if with_gradient else "velocity", backend,
        frac.describe("x-planes"),
        f"{fmt_count(pairs_total)} of {fmt_count(all_pairs)} "
        f"({100 * pairs_total / all_pairs:.1f}%)",
        fmt_time(seconds_full), fmt_time(cpu_full), fmt_time(first), f"{fmt_count(rate)}/s",
        f"{fmt_count(all_pairs / seconds_full)}/s",
        *_gflops_cells(flops.total(backend, True, with_gradient), rate, peak),
        f"{fmt_time(base_full)} (from {idx.size} pts)", fmt_ratio(base_full, seconds_full),
        fmt_sci(diff),
    ]  # fmt: skip


def run_dense(one_jets, with_gradient, backends, flops, peak, quick):
    q, p, mu = random_jets(N_PARTICLES, 3, BOX, seed=0, one_jets=one_jets)
    pts_all = GridSpec((64,) * 3, [0.0] * 3, [BOX] * 3).points()
    n = q.shape[0]
    base_pts = subset(pts_all, BASELINE_PAIRS[with_gradient] // n)
    base = timed(lambda: dense_field(base_pts, q, p, mu, SIGMA, with_gradient=with_gradient), 1)
    base_rate = base_pts.shape[0] * n / base.median
    case = (
        f"{'1' if one_jets else '0'}-jets, {'velocity + gradient' if with_gradient else 'velocity'}"
    )
    rows = []
    for backend in backends:
        field = make_field(q, p, mu, SIGMA, tol=0.0, backend=backend)
        budget = DENSE_PAIRS[backend][with_gradient] // (100 if quick else 1)
        ours_pts = pts_all[: max(1, min(pts_all.shape[0], budget // n))]
        evaluate(field, ours_pts[:64], with_gradient)  # compile / cache load
        ours = timed(lambda f=field, x=ours_pts: evaluate(f, x, with_gradient), 3)
        ours_rate = ours_pts.shape[0] * n / ours.median
        v, g = evaluate(field, base_pts, with_gradient)
        diff = _relative_difference(v, base.value[0])
        if with_gradient:
            diff = max(diff, _relative_difference(g, base.value[1]))
        flops_per_pair = flops.total(backend, one_jets, with_gradient)
        rows.append(
            [case, f"jetsolve {backend}, tol=0", fmt_count(ours_pts.shape[0] * n),
             fmt_time(ours.median), fmt_time(ours.cpu_median), f"{fmt_count(ours_rate)}/s",
             *_gflops_cells(flops_per_pair, ours_rate, peak),
             fmt_ratio(ours_rate, base_rate), fmt_sci(diff)]
        )  # fmt: skip
    rows.append(
        [
            case,
            "baseline: kernel_jet + einsum",
            fmt_count(base_pts.shape[0] * n),
            fmt_time(base.median),
            fmt_time(base.cpu_median),
            f"{fmt_count(base_rate)}/s",
            "-",
            "-",
            "-",
            "1x",
            "-",
        ]
    )
    return rows


def main(argv=None) -> None:
    args = parser(__doc__.splitlines()[0]).parse_args(argv)
    if args.quick:
        BASELINE_PAIRS.update({False: 50_000, True: 10_000})
    grids = (12, 16) if args.quick else (64, 128)
    backends = field_backends()
    peak_start = matmul_gflops()
    flops = FlopTable()

    warm = warm_up_backends()
    print("## Evaluation benchmark" + (" (--quick)" if args.quick else ""))
    print()
    print(machine_header())
    print(f"- {warm}")
    baseline = Baseline()
    timings = [
        (res, g, b, run_truncated(b, res, g, args.full_limit, flops, None, baseline))
        for res in grids
        for g, _ in PATHS
        for b in backends
    ]
    dense_timings = [
        (one, g, run_dense(one, g, backends, flops, None, args.quick))
        for one, g in ((False, False), (True, False), (True, True))
    ]
    peak_end = matmul_gflops()
    peak = max(peak_start, peak_end)
    print(
        "- float64 matmul 2000x2000 (numpy @, OpenBLAS, all threads): "
        f"{peak:.1f} GFLOP/s, the better of "
        f"{peak_start:.1f} (before) and {peak_end:.1f} (after the runs) (2 n^3 / median of 5)"
    )
    print()
    rows = [_rescale(row, peak) for _, _, _, row in timings]
    headers = [
        "grid", "path", "backend", "how measured", "pairs within cutoff (of n*m)",
        "time, whole grid", "CPU time", "first call (64 pts)", "pairs/s (within cutoff)",
        "n*m / time", "flops/pair", "GFLOP/s", "of matmul rate", "baseline, whole grid (scaled)",
        "speed-up vs baseline", "max rel. diff vs baseline",
    ]  # fmt: skip
    print(
        "### Truncated evaluation (tol = 1e-9, cutoff ~5.46 sigma), "
        f"{N_PARTICLES} 3D 1-jets in a {BOX:g} sigma box"
    )
    print()
    print(markdown_table(headers, rows))
    print()
    print(
        f"### Dense sums (every pair, no truncation), {N_PARTICLES} 3D particles, "
        "points from the 64^3 grid"
    )
    print()
    dense_rows = [_rescale(row, peak) for _, _, rows_ in dense_timings for row in rows_]
    headers = [
        "particles, path",
        "implementation",
        "pairs timed",
        "time (median of 3)",
        "CPU time",
        "pairs/s",
        "flops/pair",
        "GFLOP/s",
        "of matmul rate",
        "speed-up vs baseline",
        "max rel. diff vs baseline",
    ]
    print(markdown_table(headers, dense_rows))
    print()
    print(
        "flops/pair, numpy: counted by running field._pair_terms on instrumented arrays "
        "(bench/flops.py): every element an arithmetic ufunc writes is 1 flop (broadcast "
        "products by the identity, zeros included), einsum = its multiplications + additions, "
        "trace = its additions; plus the d subtractions of the displacement and the d (+ d^2) "
        "additions of the accumulation ('outside'). numba: the Python source of the fastsum "
        "pair loop (.py_func) run on counting floats, per visited pair. exp counted as 1 flop "
        "in both (numba's exp is a ~30-flop polynomial; numpy's a library call). "
        f"Counts: {flops.describe()}. "
        "GFLOP/s = flops/pair x pairs/s; for truncated rows the pairs are those within the "
        "cutoff (the numba cell list also visits pairs outside it, so its executed rate is "
        "higher). numpy evaluation runs on one core; numba and the matmul use all cores. "
        "Baseline times are measured on the stated number of grid points and scaled by "
        "(grid points / those points); max rel. diff = max |ours - baseline| / max |baseline| "
        "on those points (velocity and gradient; for truncated rows, values taken from the "
        "timed evaluation of the grid). "
        "CPU time: process CPU time (all threads) of the same calls; numpy runs on one core, "
        "so on a loaded machine its CPU time is the better estimate of an idle machine's wall "
        "time. first call: a 64-point evaluation on a fresh field (numba: includes loading or "
        "compiling the kernels). "
        "Pair counts: scipy cKDTree.count_neighbors at the cutoff radius. "
        f"{load_line()} at the end."
    )
    if args.profile:
        res = grids[0]
        pts = GridSpec((res,) * 3, [0.0] * 3, [BOX] * 3).points()
        q, p, mu = random_jets(N_PARTICLES, 3, BOX, seed=0)
        for backend in backends:
            field = make_field(q, p, mu, SIGMA, backend=backend)
            field.velocity(pts[:64])
            print()
            print(f"### cProfile of velocity_and_gradient, {res}^3 grid, backend {backend}")
            print("```")
            print(profile_call(lambda f=field: f.velocity_and_gradient(pts)))
            print("```")


if __name__ == "__main__":
    main()
