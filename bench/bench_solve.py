"""Benchmark of ``jetsolve.solve.momenta.solve_momenta`` against a dense numpy baseline.

3D: 1-jets on a helix (radius 4 sigma, pitch 4 sigma, consecutive particles
exactly sigma apart), n = 50, 200, 1000, 5000.  2D: 1-jets on an Archimedean
spiral (inner radius 4 sigma, 4 sigma between turns, consecutive particles
sigma apart), n = 100, 1000.  Targets: the unit tangent as velocity and a
seeded random trace-free gradient (entries ~ N(0, 0.5^2)).  Shared sigma = 1.

Baseline (``baseline.dense_solve``): the full collocation matrix from
``kernel_jet`` for all n^2 pairs and ``numpy.linalg.solve``; run only while
the matrix fits comfortably (<= 12000 unknowns, 1.1 GiB).

Run: ``.venv/bin/python bench/bench_solve.py [--quick] [--profile]``.
"""

from __future__ import annotations

# common first: it applies --blas-threads before numpy is loaded.
from common import (  # isort: skip
    MEMORY_METHOD,
    PeakMemory,
    fmt_bytes,
    fmt_ratio,
    fmt_sci,
    fmt_time,
    helix_at_spacing,
    machine_header,
    markdown_table,
    parser,
    profile_call,
    spiral_at_spacing,
    timed,
    trace_free,
    warm_up_backends,
)

import time

import numpy as np
from baseline import collocation_matrix, dense_solve
from scipy.spatial import cKDTree

from jetsolve.kernel.truncation import cutoff_ratio
from jetsolve.solve import _assembly_compiled as fast_assembly
from jetsolve.solve.factorised import CONDITION_ITERATIONS
from jetsolve.solve.momenta import REFINE_BELOW, solve_momenta

SIGMA = 1.0
#: Dense baseline only up to this many unknowns (the matrix is 8 N^2 bytes: 1.1 GiB here).
BASELINE_MAX_UNKNOWNS = 12000
#: When jetsolve picks a sparse method, also time its dense path (dense=True) up to this many
#: unknowns.
FORCED_DENSE_MAX_UNKNOWNS = 5000
#: Exact 1-norm condition number (needs the inverse) only up to this many unknowns.
EXACT_COND_MAX_UNKNOWNS = 5000
GOALS = ((3, 200, 0.020), (3, 5000, 2.0))
MEMORY_GOAL = 2 * 2**30

FULL_CASES = [(3, 50), (3, 200), (3, 1000), (3, 5000), (2, 100), (2, 1000)]
QUICK_CASES = [(3, 20), (3, 60), (2, 40)]


def make_case(dim: int, n: int):
    """Positions, target velocity and trace-free target gradient of one case."""
    if dim == 3:
        q, tangent = helix_at_spacing(n, SIGMA, radius=4.0 * SIGMA, pitch=4.0 * SIGMA)
    else:
        q, tangent = spiral_at_spacing(n, SIGMA, r0=4.0 * SIGMA, separation=4.0 * SIGMA)
    rng = np.random.default_rng(n)
    grad = trace_free(0.5 * rng.standard_normal((n, dim, dim)))
    return q, tangent, grad


def repeats_for(n: int) -> int:
    return 7 if n <= 200 else (3 if n <= 1000 else 1)


def _run_jetsolve(q, tv, tg, dense, unknowns):
    n = q.shape[0]
    order = np.ones(n, dtype=int)
    call = lambda: solve_momenta(q, SIGMA, tv, order, tg, dense=dense)  # noqa: E731
    with PeakMemory() as mem:
        first = timed(call, 1)
    repeats = (
        1 if dense and unknowns > 2500 else repeats_for(n)
    )  # a forced dense path: once when slow
    rest = timed(call, repeats - 1) if repeats > 1 else None
    times = first.times + (rest.times if rest else [])
    cpu = first.cpu + (rest.cpu if rest else [])
    return first.value, times, cpu, mem.bytes


def _relative_difference(result, base) -> float:
    ours = np.concatenate([result.momenta.ravel(), result.mu.ravel()])
    theirs = np.concatenate([base.momenta.ravel(), base.mu.ravel()])
    return float(np.abs(ours - theirs).max() / np.abs(theirs).max())


def run_case(dim: int, n: int):
    q, tv, tg = make_case(dim, n)
    unknowns = n * (dim + dim * dim - 1)
    tree = cKDTree(q)
    neighbours = (
        2.0 * tree.query_pairs(cutoff_ratio(1e-9) * SIGMA, output_type="ndarray").shape[0] / n
    )
    spacing = float(tree.query(q, k=2)[0][:, 1].min())

    base = base_time = base_mem = exact_cond = None
    if unknowns <= BASELINE_MAX_UNKNOWNS:
        with PeakMemory() as mem:
            first = timed(lambda: dense_solve(q, SIGMA, tv, tg), 1)
        base_mem = mem.bytes
        more = repeats_for(n) - 1 if unknowns <= 2500 else 0
        times = first.times + (
            timed(lambda: dense_solve(q, SIGMA, tv, tg), more).times if more else []
        )
        base, base_time = first.value, float(np.median(times))
        if unknowns <= EXACT_COND_MAX_UNKNOWNS:
            exact_cond = float(np.linalg.cond(collocation_matrix(q, SIGMA), 1))

    rows = []
    result, times, cpu, mem = _run_jetsolve(q, tv, tg, None, unknowns)
    runs = [(None, result, times, cpu, mem)]
    if not result.method.startswith("dense") and unknowns <= FORCED_DENSE_MAX_UNKNOWNS:
        runs.append(
            (True, *_run_jetsolve(q, tv, tg, True, unknowns))
        )  # the dense path jetsolve skipped
    for dense, result, times, cpu, mem in runs:
        rows.append(
            {
                "dim": dim,
                "n": n,
                "unknowns": unknowns,
                "neighbours": neighbours,
                "spacing": spacing,
                "method": result.method + (" (forced dense=True)" if dense else ""),
                "time": float(np.median(times)),
                "min_time": min(times),
                "cpu": float(np.median(cpu)),
                "repeats": len(times),
                "base_time": base_time,
                "condition": result.condition,
                "exact_cond": exact_cond,
                "residual": result.residual,
                "diff": None if base is None else _relative_difference(result, base),
                "memory": mem,
                "base_memory": base_mem,
            }
        )
    return rows


def format_rows(results) -> str:
    headers = [
        "d", "n", "unknowns", "neighbours/particle", "method", "time: median (min) of k",
        "CPU time (median)", "baseline time", "speed-up (baseline/jetsolve)", "condition estimate",
        "exact cond_1 (dense)", "residual",
        "rel. diff vs baseline", "peak memory", "baseline peak memory",
    ]  # fmt: skip
    rows = []
    for r in results:
        rows.append(
            [
                r["dim"], r["n"], r["unknowns"], f"{r['neighbours']:.0f}", r["method"],
                f"{fmt_time(r['time'])} ({fmt_time(r['min_time'])}) k={r['repeats']}",
                fmt_time(r["cpu"]),
                fmt_time(r["base_time"]) if r["base_time"] is not None
                else "skipped: dense matrix would not fit",
                fmt_ratio(r["base_time"], r["time"]), fmt_sci(r["condition"]),
                fmt_sci(r["exact_cond"]),
                fmt_sci(r["residual"]), fmt_sci(r["diff"]), fmt_bytes(r["memory"]),
                fmt_bytes(r["base_memory"]) if r["base_memory"] is not None else "-",
            ]
        )  # fmt: skip
    return markdown_table(headers, rows)


def format_goals(results) -> str:
    rows = []
    for dim, n, limit in GOALS:
        hits = [
            r for r in results if r["dim"] == dim and r["n"] == n and "forced" not in r["method"]
        ]
        if hits:
            t = hits[0]["time"]
            rows.append(
                [
                    f"{dim}D n={n} under {fmt_time(limit)}",
                    fmt_time(t),
                    "met" if t < limit else f"not met ({t / limit:.0f}x over)",
                ]
            )
    worst = max(results, key=lambda r: r["memory"])
    rows.append(
        [
            f"memory well under {fmt_bytes(MEMORY_GOAL)}",
            f"{fmt_bytes(worst['memory'])} ({worst['dim']}D n={worst['n']}, {worst['method']})",
            "met (under half of it)"
            if worst["memory"] < MEMORY_GOAL / 2
            else (
                "under the limit but not well under (criterion used: < half)"
                if worst["memory"] < MEMORY_GOAL
                else "not met"
            ),
        ]
    )
    return markdown_table(["goal", "measured", "verdict"], rows)


def main(argv=None) -> None:
    p = parser(__doc__.splitlines()[0])
    p.add_argument(
        "--max-n",
        type=int,
        default=None,
        metavar="N",
        help="only the cases with at most N particles",
    )
    args = p.parse_args(argv)
    cases = QUICK_CASES if args.quick else FULL_CASES
    if args.max_n is not None:
        cases = [c for c in cases if c[1] <= args.max_n]
    q, tv, tg = make_case(3, 8)
    solve_momenta(q, SIGMA, tv, np.ones(8, dtype=int), tg)  # warm-up: lazy imports, thread pool
    warm = warm_up_backends()
    t0 = time.perf_counter()
    fast_assembly.warm_up()
    warm += f"; assembly kernels (fast_assembly.warm_up): {fmt_time(time.perf_counter() - t0)}"
    print("## Solve benchmark" + (" (--quick)" if args.quick else ""))
    print()
    print(machine_header())
    print(f"- {warm}")
    print()
    results = []
    for dim, n in cases:
        results += run_case(dim, n)
    print(format_rows(results))
    print()
    print(
        "Helix (3D): radius 4 sigma, pitch 4 sigma; spiral (2D): inner radius 4 sigma, "
        "4 sigma between turns; nearest-neighbour distance = sigma "
        f"(measured min {min(r['spacing'] for r in results):.4f} sigma); "
        "'neighbours/particle' counts particles within the truncation radius "
        f"{cutoff_ratio(1e-9):.2f} sigma (tol 1e-9). "
        "time: wall time of the whole solve_momenta call (checks, assembly, factorisation, "
        "condition estimate, residual on the field and, while that is above "
        f"{REFINE_BELOW:g} of the targets, up to 2 refinement steps), median of k runs; "
        "CPU time: process CPU time of the same calls (all threads: with one BLAS thread and "
        "no numba it is close to the wall time the call takes on an idle machine). "
        "residual: SolveResult.residual (max relative error of velocity "
        "and trace-free gradient at the particles, evaluated from the field). "
        "rel. diff vs baseline: max |(p, mu) - (p, mu)_dense| / max |(p, mu)_dense|. "
        "condition estimate: SolveResult.condition (1-norm: LAPACK dpocon on a dense Cholesky "
        "factor; otherwise the Hager-Higham estimator of LAPACK's dlacn2 through the band or "
        "sparse solves (banded PCG: its preconditioner's), "
        f"{CONDITION_ITERATIONS} unit-vector steps); "
        "exact cond_1 = numpy.linalg.cond(M, 1) of the dense matrix. "
        f"Memory: {MEMORY_METHOD}, measured on the first of the k runs."
    )
    print()
    print(format_goals(results))
    if args.profile:
        for dim, n in [(d, n) for d, n, _ in GOALS if (d, n) in cases] or [cases[-2]]:
            q, tv, tg = make_case(dim, n)
            print()
            print(f"### cProfile of solve_momenta, {dim}D n={n} (default method)")
            print("```")
            print(
                profile_call(
                    lambda q=q, tv=tv, tg=tg, n=n: solve_momenta(
                        q, SIGMA, tv, np.ones(n, dtype=int), tg
                    )
                )
            )
            print("```")


if __name__ == "__main__":
    main()
