"""Benchmark of ``jetsolve.fit.ratio_fit.project_to_ratio``: smoke plumes in .jetz files of R:1.

Inputs (``plume.py``): a 2D 256^2 and a 3D 64^3 velocity field from a PhiFlow 3.4 smoke
plume (numpy backend on the CPU), staggered velocity averaged to the cell centres, cached in
``~/.cache/jetfield-bench/`` and simulated when missing (minutes; needs the ``bench`` extra:
``bash scripts/bench-setup.sh``).

Each field is fitted at 10:1 and 30:1 in real bytes: the .jetz file (header, zip structure and
all) against the raw float32 samples, prod(resolution) * d * 4 bytes.  The fit chooses the
lattice, the order (0- and 1-jets swept, the least held-out error kept) and sigma; the final
fit runs to the least-squares optimum.  At the file's bytes, in the same process and on the
same samples (``fit.baselines``): the grid resampled linearly and with cubic splines, and zfp
in fixed-rate mode.  Errors are relative L2 and the largest component error over all samples;
divergence is the mean |div u| by finite differences on the input grid.  Time is the wall time
of ``project_to_ratio`` (sweeps of both orders, the final fit, the report with its baselines)
and its CPU time (every thread, and the side process that sweeps one order while this one
sweeps the other: ``ProjectionOptions.cores``, all of this machine's as in the CLI), after
the numba kernels were loaded on a small input; memory is the peak RSS increase of the call
(``common.PeakMemory``) plus the largest peak RSS of a side process so far (an upper bound:
the two peaks need not meet).
The jetsolve console script runs one BLAS thread a process (``jetsolve/_entry.py``):
``--blas-threads 1`` times what ``jetsolve project FIELD --ratio R`` runs.

Goals (issue 21): at 10:1 the particles' relative L2 at most 0.5x the better of the linear
and cubic resamples; the 3D 64^3 case in under 60 s and 2 GB.

Run::

    .venv/bin/python bench/bench_projection.py --blas-threads 1 [--quick] [--ratios 10 30] \\
        [--dims 2 3] [--orders 0 1] [--precision float32]
"""

from __future__ import annotations

# common first: it applies --blas-threads before numpy is loaded.
from common import (  # isort: skip
    MEMORY_METHOD,
    PeakMemory,
    fmt_bytes,
    fmt_sci,
    fmt_time,
    load_line,
    machine_header,
    markdown_table,
    parser,
)

import resource
import time

import numpy as np
from plume import PlumeSpec, load_plume

from jetsolve.field.grid_field import GridField
from jetsolve.fit.projection import project
from jetsolve.fit.projection_options import ProjectionOptions, machine_cores
from jetsolve.fit.ratio_fit import project_to_ratio

FIELDS = (PlumeSpec(2, 256, 100), PlumeSpec(3, 64, 50))
QUICK_FIELDS = (PlumeSpec(2, 64, 20), PlumeSpec(3, 32, 6))


def warm_up() -> float:
    """Load (or compile) the numba kernels of the fit on a tiny input; seconds taken."""
    started = time.perf_counter()
    rng = np.random.default_rng(0)
    for d in (2, 3):
        v = rng.normal(size=(*(8,) * d, d))
        project(
            GridField(v, np.zeros(d), np.ones(d)),
            ProjectionOptions(particles=8, sigma=0.3, method="matrix-free", maxiter=2),
        )
    return time.perf_counter() - started


def _side_processes() -> tuple[float, int]:
    """CPU seconds of the ended side processes so far, and the largest peak RSS among them."""
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime, use.ru_maxrss * 1024


def _row(spec, ratio, report, seconds, cpu, memory) -> list[str]:
    rows = {row["method"]: row for row in report["comparison"]}
    ours = rows["particles"]
    resample = min(rows["linear resample"]["relative_l2"], rows["cubic resample"]["relative_l2"])
    zfp = rows.get("zfp")
    conv = report["convergence"]
    return [
        f"{spec.dim}D {spec.res}^{spec.dim}",
        f"{ratio:g}:1 ({report['compressionRatio']:.2f})",
        f"{report['bytes']['jetz']:,}",
        str(report["order"]),
        f"{report['particles']:,}",
        f"{report['sigma'] / report['spacing']:.2f}",
        f"{ours['relative_l2']:.4f}",
        f"{rows['linear resample']['relative_l2']:.4f}",
        f"{rows['cubic resample']['relative_l2']:.4f}",
        f"{ours['relative_l2'] / resample:.2f}x",
        "-" if zfp is None else f"{zfp['relative_l2']:.4f}",
        f"{fmt_sci(ours['max_abs'])} / {fmt_sci(rows['cubic resample']['max_abs'])}"
        + ("" if zfp is None else f" / {fmt_sci(zfp['max_abs'])}"),
        f"{fmt_sci(ours['divergence_mean'])} / "
        f"{fmt_sci(rows['cubic resample']['divergence_mean'])}",
        f"{conv['iterations']} it., {'converged' if conv['converged'] else 'NOT converged'}",
        fmt_time(seconds),
        fmt_time(cpu),
        fmt_bytes(memory),
    ]


def main() -> None:
    p = parser(__doc__.splitlines()[0])
    p.add_argument(
        "--ratios",
        type=float,
        nargs="+",
        default=[10.0, 30.0],
        help="ratios of the .jetz file against the raw float32 samples (default 10 30)",
    )
    p.add_argument(
        "--dims",
        type=int,
        nargs="+",
        default=[2, 3],
        choices=(2, 3),
        help="inputs to run: 2D and/or 3D (default 2 3)",
    )
    p.add_argument(
        "--orders",
        type=int,
        nargs="+",
        default=[0, 1],
        choices=(0, 1),
        help="jet orders the fit may choose from (default 0 1)",
    )
    p.add_argument("--precision", choices=("float32", "float16"), default="float32")
    args = p.parse_args()
    print(machine_header())
    print(f"- memory: {MEMORY_METHOD}")
    print(f"- numba kernels loaded/compiled before timing: {fmt_time(warm_up())}")
    rows, goals = [], []
    for spec in [f for f in (QUICK_FIELDS if args.quick else FIELDS) if f.dim in args.dims]:
        velocity, lo, hi, info = load_plume(spec)
        data = GridField(velocity.astype(float), lo, hi)
        print(
            f"- input: {info['description']} "
            f"(simulated in {info['simulationSeconds']:.0f} s; {info['path']})"
        )
        for ratio in args.ratios:
            print(f"  running {spec.dim}D {spec.res}^{spec.dim}, {ratio:g}:1 ({load_line()})")
            options = ProjectionOptions(precision=args.precision, cores=machine_cores())
            side_cpu = _side_processes()[0]
            with PeakMemory() as mem:
                started, started_cpu = time.perf_counter(), time.process_time()
                fit = project_to_ratio(data, ratio, options, orders=tuple(args.orders))
                seconds, cpu = time.perf_counter() - started, time.process_time() - started_cpu
            side_cpu_after, side_peak = _side_processes()
            cpu += side_cpu_after - side_cpu
            memory = mem.bytes + side_peak
            r = fit.result.report
            rows.append(_row(spec, ratio, r, seconds, cpu, memory))
            tried = ", ".join(
                f"order {t['order']}: {t['particles']:,} particles, "
                f"held-out {t['holdoutError']:.4f}"
                for t in r["ratio"]["orders"]
            )
            sweep = [
                (round(s.ratio, 2), round(s.holdout_error, 4), s.converged)
                for s in fit.result.sweep
            ]
            print(
                f"  done in {fmt_time(seconds)} (CPU {fmt_time(cpu)}, {load_line()}; side "
                f"process peak RSS {fmt_bytes(side_peak)}), "
                f"{fit.fits} final fit(s); tried {tried}; sweep {sweep}",
                flush=True,
            )
            print(f"  verdict: {r['verdict']}", flush=True)
            if ratio == 10:
                by = {row["method"]: row["relative_l2"] for row in r["comparison"]}
                best = min(by["linear resample"], by["cubic resample"])
                goals.append(
                    f"- {spec.dim}D 10:1: particles {by['particles']:.4f} = "
                    f"{by['particles'] / best:.2f}x the better resample ({best:.4f}; goal <= 0.5x)"
                    + (
                        f"; {fmt_time(seconds)}, {fmt_bytes(memory)} (goal < 60 s, < 2 GB)"
                        if spec.dim == 3
                        else ""
                    )
                )
    print()
    print(
        markdown_table(
            [
                "input",
                "ratio (real)",
                ".jetz bytes",
                "order",
                "particles",
                "sigma/h",
                "particles rel. L2",
                "linear rel. L2",
                "cubic rel. L2",
                "particles / better resample",
                "zfp rel. L2",
                "max err: particles / cubic / zfp",
                "mean abs div (FD): particles / cubic",
                "final solve",
                "time",
                "CPU time",
                "peak memory",
            ],
            rows,
        )
    )
    print()
    print("\n".join(goals))
    print(f"\n- {load_line()} at end")


if __name__ == "__main__":
    main()
