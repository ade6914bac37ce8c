"""When a ratio fit's second core pays: ``project_to_ratio`` at ``cores=1`` against ``cores=2``.

With two cores the fit sweeps the 0- and 1-jet orders side by side, one of them in a spawned
process (``jetsolve.fit.side_process``), and runs the final fit's products on two threads.
Spawning costs an interpreter and jetsolve's imports, so on a small field the second core
costs more than it saves; this script finds the size where it starts to pay, which is what
``ratio_fit.SIDE_PROCESS_MIN_SAMPLES`` is set from. The server's projection jobs (the editor's
Project dialog) and the CLI both go through it.

Fields: the velocity of 24 random 1-jets (seed 0) sampled on 2D and 3D grids of growing sides,
fitted at 10:1 (float32). Each size is fitted ``--repeats`` times at each core count,
alternating, after the numba kernels were loaded; the table gives the medians and
cores=2 / cores=1.

Run::

    .venv/bin/python bench/bench_ratio_cores.py --blas-threads 1 [--quick] [--repeats 3] \\
        [--dims 2 3]
"""

from __future__ import annotations

# common first: it applies --blas-threads before numpy is loaded.
from common import load_line, machine_header, markdown_table, parser, random_jets  # isort: skip

import statistics
import time

import numpy as np

from jetsolve.field.grid_field import GridField
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.fit import ratio_fit
from jetsolve.fit.projection_options import ProjectionOptions

SIDES = {2: (32, 64, 96, 128, 192), 3: (16, 20, 24, 28, 32)}
QUICK_SIDES = {2: (32, 64), 3: (16,)}
RATIO = 10.0


def field(dim: int, side: int) -> GridField:
    """24 random 1-jets of sigma 0.15 in the unit box, sampled at ``side`` cells a side."""
    q, p, mu = random_jets(24, dim, 1.0, seed=0)
    source = JetField(q, p, mu, 0.15)
    grid = GridSpec((side,) * dim, np.zeros(dim), np.ones(dim))
    return GridField(sample_velocity(source, grid), np.zeros(dim), np.ones(dim))


def seconds(data: GridField, cores: int) -> float:
    """Wall time of one ratio fit at ``cores``."""
    started = time.perf_counter()
    ratio_fit.project_to_ratio(data, RATIO, ProjectionOptions(cores=cores))
    return time.perf_counter() - started


def main() -> None:
    p = parser(__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3, help="fits per size and core count")
    p.add_argument("--dims", type=int, nargs="+", choices=(2, 3), default=(2, 3))
    args = p.parse_args()
    sides = {d: s for d, s in (QUICK_SIDES if args.quick else SIDES).items() if d in args.dims}
    threshold = ratio_fit.SIDE_PROCESS_MIN_SAMPLES
    ratio_fit.SIDE_PROCESS_MIN_SAMPLES = 0  # every cores=2 fit spawns its side process
    print(machine_header())
    print(load_line())
    seconds(field(2, 32), 1)  # load the numba kernels
    seconds(field(3, 12), 1)
    rows = []
    for dim, dim_sides in sides.items():
        for side in dim_sides:
            data = field(dim, side)
            one, two = [], []
            for _ in range(args.repeats):
                one.append(seconds(data, 1))
                two.append(seconds(data, 2))
            a, b = statistics.median(one), statistics.median(two)
            samples = side**dim
            rows.append(
                [
                    f"{dim}D {side}^{dim}",
                    f"{samples:,}",
                    f"{a:.2f} s",
                    f"{b:.2f} s",
                    f"{b / a:.2f}",
                ]
            )
            print(" | ".join(rows[-1]), flush=True)
    print()
    print(
        markdown_table(
            ["field", "samples", "cores=1", "cores=2 (side process)", "cores=2 / cores=1"], rows
        )
    )
    print(f"\nratio_fit.SIDE_PROCESS_MIN_SAMPLES is {threshold:,}")
    print(load_line())


if __name__ == "__main__":
    main()
