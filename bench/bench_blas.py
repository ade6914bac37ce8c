"""Benchmark of BLAS thread pools: numpy's and scipy's OpenBLAS alternating, by thread count.

numpy and scipy wheels each bundle an OpenBLAS with its own thread pool.  A
jetsolve solve calls both (numpy einsum/tensordot/matmul, scipy Cholesky/LU
and triangular solves).  This times, per OPENBLAS_NUM_THREADS setting, a loop
of a numpy 300 x 300 matmul alone, a scipy 300 x 300 Cholesky alone, and the
two alternating; each setting runs in a fresh interpreter (the variable is read
when OpenBLAS loads).

Run: ``.venv/bin/python bench/bench_blas.py [--quick]``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

SIZE = 300


def _worker(loops: int) -> None:
    import time  # noqa: PLC0415

    import numpy as np  # noqa: PLC0415
    import scipy.linalg as la  # noqa: PLC0415

    rng = np.random.default_rng(0)
    a = rng.random((SIZE, SIZE))
    b = rng.random((SIZE, SIZE))
    spd = a @ a.T + SIZE * np.eye(SIZE)
    steps = {
        "numpy matmul": lambda: a @ b,
        "scipy cho_factor": lambda: la.cho_factor(spd),
        "alternating": None,
    }
    result = {}
    for _ in range(2):  # the second pass is reported (the first warms both pools)
        for name in steps:
            t0 = time.perf_counter()
            for _ in range(loops):
                if name in ("numpy matmul", "alternating"):
                    a @ b
                if name in ("scipy cho_factor", "alternating"):
                    la.cho_factor(spd)
            result[name] = (time.perf_counter() - t0) / loops
    print(json.dumps(result))


def main() -> None:
    if "--worker" in sys.argv:
        _worker(int(sys.argv[sys.argv.index("--worker") + 1]))
        return
    # common is imported here only (it loads numpy, whose BLAS settings the workers must not
    # inherit).
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from common import fmt_time, load_line, machine_header, markdown_table  # noqa: PLC0415

    quick = "--quick" in sys.argv
    loops = 20 if quick else 200
    print("## BLAS thread-pool benchmark" + (" (--quick)" if quick else ""))
    print()
    print(machine_header())
    print()
    rows = []
    for threads in ("1", "2"):
        env = dict(os.environ, OPENBLAS_NUM_THREADS=threads)
        out = subprocess.run(
            [sys.executable, __file__, "--worker", str(loops)],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        r = json.loads(out.stdout.strip().splitlines()[-1])
        alone = r["numpy matmul"] + r["scipy cho_factor"]
        rows.append([threads, fmt_time(r["numpy matmul"]), fmt_time(r["scipy cho_factor"]),
                     fmt_time(r["alternating"]), f"{r['alternating'] / alone:.2f}"])  # fmt: skip
    print(
        markdown_table(
            [
                "OPENBLAS_NUM_THREADS",
                "numpy 300^2 matmul",
                "scipy 300^2 cho_factor",
                "alternating (one of each)",
                "alternating / (sum of the two alone)",
            ],
            rows,
        )
    )
    print()
    print(
        f"Per-iteration wall time, mean of {loops} iterations (second pass). "
        f"{load_line()} at the end."
    )


if __name__ == "__main__":
    main()
