"""Benchmark of ``jetsolve.fit.projection.project``: smoke plumes compressed into jet particles.

Inputs (``plume.py``): a 2D 256^2 and a 3D 64^3 velocity field from a PhiFlow 3.4 smoke
plume (numpy backend on the CPU), staggered velocity averaged to the cell centres, cached in
``~/.cache/jetfield-bench/`` and simulated when missing (minutes; needs the ``bench`` extra:
``bash scripts/bench-setup.sh``).

Each field is compressed at 10:1 and 30:1 (float32 grid bytes / float32 particle bytes:
position, momentum, sigma and, for 1-jets, mu per particle) with a regular particle grid,
sigma chosen automatically (held-out samples) and the default solver (``fit_grid``: the
matrix-free CGLS at these sizes).  Baseline, in the same process and at equal storage: the grid
downsampled to the same number of floats and linearly upsampled (``projection.baseline_error``,
part of every report).  Errors are relative L2 and max |error| over all samples; divergence
is finite differences on the input grid (the particles' field is analytically divergence-free:
``outputAnalyticMax``).  Time is the wall time of ``project`` (sigma sweep, fit, report) and
its CPU time (both threads), after the numba kernels were loaded on a small input; memory is
the peak RSS increase of the call (``common.PeakMemory``).

Run::

    .venv/bin/python bench/bench_projection.py [--quick] [--order 0|1] [--ratios 10 30] \\
        [--dims 2 3]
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

import time

import numpy as np
from plume import PlumeSpec, load_plume

from jetsolve.field.grid_field import GridField
from jetsolve.fit.projection import project
from jetsolve.fit.projection_options import ProjectionOptions

FIELDS = (PlumeSpec(2, 256, 100), PlumeSpec(3, 64, 50))
QUICK_FIELDS = (PlumeSpec(2, 64, 20), PlumeSpec(3, 32, 6))


def particles_for(data: GridField, ratio: float, order: int) -> int:
    d = data.dim
    per_particle = 2 * d + 1 + (d * d if order == 1 else 0)
    return max(1, int(round(np.prod(data.grid.resolution) * d / (ratio * per_particle))))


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


def main() -> None:
    p = parser(__doc__.splitlines()[0])
    p.add_argument(
        "--order",
        type=int,
        nargs="+",
        default=[0],
        choices=(0, 1),
        help="jet orders to run (default 0)",
    )
    p.add_argument(
        "--ratios",
        type=float,
        nargs="+",
        default=[10.0, 30.0],
        help="compression ratios (default 10 30)",
    )
    p.add_argument(
        "--dims",
        type=int,
        nargs="+",
        default=[2, 3],
        choices=(2, 3),
        help="inputs to run: 2D and/or 3D (default 2 3)",
    )
    args = p.parse_args()
    print(machine_header())
    print(f"- memory: {MEMORY_METHOD}")
    print(f"- numba kernels loaded/compiled before timing: {fmt_time(warm_up())}")
    rows = []
    for spec in [f for f in (QUICK_FIELDS if args.quick else FIELDS) if f.dim in args.dims]:
        velocity, lo, hi, info = load_plume(spec)
        data = GridField(velocity.astype(float), lo, hi)
        print(
            f"- input: {info['description']} "
            f"(simulated in {info['simulationSeconds']:.0f} s; {info['path']})"
        )
        for order in args.order:
            for ratio in args.ratios:
                options = ProjectionOptions(
                    layout="grid", particles=particles_for(data, ratio, order), order=order
                )
                print(
                    f"  running {spec.dim}D {spec.res}^{spec.dim}, {ratio:g}:1, order {order} "
                    f"({load_line()})",
                    flush=True,
                )
                with PeakMemory() as mem:
                    started, started_cpu = time.perf_counter(), time.process_time()
                    result = project(data, options)
                    seconds, cpu = time.perf_counter() - started, time.process_time() - started_cpu
                r = result.report
                sweep = result.sweep
                b = r["baseline"]
                div = r["divergence"]
                rows.append(
                    [
                        f"{spec.dim}D {spec.res}^{spec.dim}",
                        f"{ratio:g}:1 ({r['compressionRatio']:.1f})",
                        str(order),
                        str(r["particles"]),
                        f"{r['sigma'] / r['spacing']:.2f}",
                        f"{r['relativeL2']:.4f}",
                        f"{b['relativeL2']:.4f}",
                        f"{b['relativeL2'] / r['relativeL2']:.2f}x",
                        fmt_sci(r["max"]),
                        fmt_sci(b["max"]),
                        f"{fmt_sci(div['inputFdMean'])} / {fmt_sci(div['outputFdMean'])}",
                        fmt_sci(div["outputAnalyticMax"]),
                        f"{r['method']}, {r['iterations']} it.",
                        fmt_time(seconds),
                        fmt_time(cpu),
                        fmt_bytes(mem.bytes),
                    ]
                )
                print(
                    f"  done in {fmt_time(seconds)} (CPU {fmt_time(cpu)}, {load_line()}): "
                    f"rel. L2 {r['relativeL2']:.4f} vs baseline {b['relativeL2']:.4f}; "
                    f"sweep {[(round(s.ratio, 2), round(s.holdout_error, 4)) for s in sweep]}",
                    flush=True,
                )
    print()
    print(
        markdown_table(
            [
                "input",
                "ratio (actual)",
                "order",
                "particles",
                "sigma/h",
                "rel. L2",
                "baseline rel. L2",
                "baseline/ours",
                "max err",
                "baseline max err",
                "mean abs div: input / output (FD)",
                "output div (analytic max)",
                "final solve",
                "time",
                "CPU time",
                "peak memory",
            ],
            rows,
        )
    )
    print(f"\n- {load_line()} at end")


if __name__ == "__main__":
    main()
