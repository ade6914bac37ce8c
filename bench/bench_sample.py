"""Benchmark of ``jetsolve.field.sampling.sample_velocity`` on large cell-centred grids.

Case A: a 128^3 grid over a box of side 20 sigma from 1000 3D 1-jets uniform in
it (seed 0; the particles of bench_eval.py); goal under 10 s.
Case B: a 256^3 grid from 27000 particles on a 30^3 lattice at spacing sigma,
the grid covering the lattice's cells ([-sigma/2, 29.5 sigma]^3); goal under
20 s; 1-jets and 0-jets.  Default truncation (tol = 1e-9), float32 output,
both JetField backends (numpy and numba).

A grid whose full run a probe slab predicts to take longer than
``--full-limit`` seconds is measured on evenly spaced slabs (the x-slabs
sample_velocity itself uses) and extrapolated linearly; the table says so.

Baseline (``baseline.dense_field``): every pair through ``kernel_jet``, timed
on a subset of the grid points and scaled to the whole grid.

Run: ``.venv/bin/python bench/bench_sample.py [--quick] [--profile] [--full-limit S]``.
"""

from __future__ import annotations

# common first: it applies --blas-threads before numpy is loaded.
from common import (  # isort: skip
    MEMORY_METHOD,
    PeakMemory,
    field_backends,
    fmt_bytes,
    fmt_count,
    fmt_ratio,
    fmt_sci,
    fmt_time,
    lattice_jets,
    load_line,
    machine_header,
    make_field,
    markdown_table,
    parser,
    profile_call,
    random_jets,
    time_fraction,
    timed,
    warm_up_backends,
)

from dataclasses import dataclass

import numpy as np
from baseline import dense_field

from jetsolve.field.sampling import POINTS_PER_SLAB, GridSpec, sample_velocity

SIGMA = 1.0
#: Pairs the baseline is timed on per case.
BASELINE_PAIRS = 1_000_000
#: When a grid is too slow to run in full, time about this many seconds of its slabs.
SLAB_TARGET = 20.0


@dataclass(frozen=True)
class Case:
    name: str
    resolution: int
    particles: tuple  # (positions, momenta, mu or None)
    lo: float
    hi: float
    goal: float


def cases(quick: bool) -> list[Case]:
    a = random_jets(1000, 3, 20.0, seed=0)
    if quick:
        b1 = lattice_jets(5, SIGMA)
        b0 = lattice_jets(5, SIGMA, one_jets=False)
        return [
            Case("A (quick): 1000 1-jets, 20 sigma box", 24, a, 0.0, 20.0, 10.0),
            Case("B (quick): 125 1-jets, lattice", 24, b1, -0.5, 4.5, 20.0),
            Case("B (quick): 125 0-jets, lattice", 24, b0, -0.5, 4.5, 20.0),
        ]
    return [
        Case("A: 1000 1-jets, 20 sigma box", 128, a, 0.0, 20.0, 10.0),
        Case(
            "B: 27000 1-jets, 30^3 lattice at sigma", 256, lattice_jets(30, SIGMA), -0.5, 29.5, 20.0
        ),
        Case(
            "B: 27000 0-jets, 30^3 lattice at sigma",
            256,
            lattice_jets(30, SIGMA, one_jets=False),
            -0.5,
            29.5,
            20.0,
        ),
    ]


def slab_grid(grid: GridSpec, start: int, stop: int) -> GridSpec:
    """The sub-grid of x-planes [start, stop) of ``grid`` (same points as those planes)."""
    h = grid.spacing[0]
    lo = grid.bounds_min.copy()
    hi = grid.bounds_max.copy()
    lo[0], hi[0] = grid.bounds_min[0] + start * h, grid.bounds_min[0] + stop * h
    return GridSpec((stop - start, *grid.resolution[1:]), lo, hi)


def _split(values: np.ndarray, slabs):
    """Views of a whole-grid array, one per slab of x-planes."""
    return [values[a:b] for a, b in slabs]


def run_case(case: Case, backend: str, full_limit: float, baseline_cache: dict):
    q, p, mu = case.particles
    field = make_field(q, p, mu, SIGMA, backend=backend)
    first = timed(lambda: field.velocity(q[:64] + 0.1), 1).median  # compile / cache load
    res = case.resolution
    grid = GridSpec((res,) * 3, [case.lo] * 3, [case.hi] * 3)
    step = max(1, POINTS_PER_SLAB // (res * res))
    slabs = [(s, min(res, s + step)) for s in range(0, res, step)]

    middle = len(slabs) // 2

    def job(units):
        if units.size == len(slabs):
            return {
                u: out
                for u, out in zip(range(len(slabs)), _split(sample_velocity(field, grid), slabs))
            }  # the real call
        return {int(u): sample_velocity(field, slab_grid(grid, *slabs[u])) for u in units}

    with PeakMemory() as mem:
        frac = time_fraction(job, len(slabs), full_limit, SLAB_TARGET, include=middle)
    # The baseline on points of the middle slab, compared with the timed output there.
    pts = slab_grid(grid, *slabs[middle]).points()
    ours = frac.value[middle].reshape(-1, 3)
    if case.name not in baseline_cache:
        count = max(1, BASELINE_PAIRS // q.shape[0])
        idx = np.arange(0, pts.shape[0], max(1, pts.shape[0] // count))[:count]
        t = timed(lambda: dense_field(pts[idx], q, p, mu, SIGMA), 1)
        baseline_cache[case.name] = (idx, t.median, t.value[0])
    idx, base_t, base_v = baseline_cache[case.name]
    base_full = base_t * res**3 / idx.size
    diff = float(np.abs(ours[idx] - base_v).max() / np.abs(base_v).max())
    t = frac.seconds_full
    return {
        "row": [
            case.name,
            f"{res}^3",
            backend,
            frac.describe("slabs"),
            fmt_time(t),
            fmt_time(frac.cpu_full),
            fmt_time(first),
            f"{fmt_count(res**3 / t)}/s",
            fmt_bytes(mem.bytes),
            f"{fmt_time(base_full)} (from {idx.size} pts)",
            fmt_ratio(base_full, t),
            fmt_sci(diff),
            f"< {fmt_time(case.goal)}: "
            + ("met" if t < case.goal else f"not met ({t / case.goal:.1f}x over)"),
        ],  # fmt: skip
        "field": field,
        "grid": grid,
        "seconds": t,
    }


def main(argv=None) -> None:
    args = parser(__doc__.splitlines()[0]).parse_args(argv)
    if args.quick:
        global BASELINE_PAIRS
        BASELINE_PAIRS = 20_000
    backends = field_backends()
    warm = warm_up_backends()
    print("## Sampling benchmark" + (" (--quick)" if args.quick else ""))
    print()
    print(machine_header())
    print(f"- {warm}")
    print()
    baseline_cache = {}
    results = [
        run_case(c, b, args.full_limit, baseline_cache) for c in cases(args.quick) for b in backends
    ]
    headers = [
        "case", "grid", "backend", "how measured", "time, whole grid", "CPU time",
        "first call (64 pts)", "grid points/s", "peak memory (timed part)",
        "baseline, whole grid (scaled)", "speed-up vs baseline", "max rel. diff vs baseline",
        "goal",
    ]  # fmt: skip
    print(markdown_table(headers, [r["row"] for r in results]))
    print()
    print(
        "time: sample_velocity wall time (float32 output, velocity only, default tol 1e-9); "
        "EXTRAPOLATED rows ran the stated evenly spaced x-slabs (each through sample_velocity "
        "on the sub-grid of those planes) and scale the time by (all slabs / slabs run). "
        "CPU time: process CPU time (all threads), scaled the same way. "
        "Baseline: dense kernel_jet sums on the stated number of points of the middle slab "
        "(always among those run), scaled by (grid points / those points); max rel. diff "
        "compares them with the float32 output there (float32 rounding alone is ~6e-8). "
        f"Memory: {MEMORY_METHOD}, over the probe and the timed part. "
        f"{load_line()} at the end."
    )
    if args.profile:
        slowest = max(results, key=lambda r: r["seconds"])
        field, grid = slowest["field"], slowest["grid"]
        one = slab_grid(grid, grid.resolution[0] // 2, grid.resolution[0] // 2 + 1)
        print()
        print(
            "### cProfile of sample_velocity on one x-plane of the slowest row: "
            f"{slowest['row'][0]}, backend {slowest['row'][2]}"
        )
        print("```")
        print(profile_call(lambda: sample_velocity(field, one)))
        print("```")


if __name__ == "__main__":
    main()
