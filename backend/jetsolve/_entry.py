"""The ``jetsolve`` console script: one BLAS thread before numpy loads, then the CLI.

numpy's and scipy's OpenBLAS pools otherwise spin against each other between calls
(bench/bench_blas.py: a 3D n=50 solve took 371 ms instead of 20 ms); the field kernels
use numba's own threads.  ``OPENBLAS_NUM_THREADS`` set by the user wins.
"""

from __future__ import annotations

import os


def main(argv=None) -> int:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from .cli import main as cli_main

    return cli_main(argv)
