"""The ``jetsolve`` console script: one BLAS thread before numpy loads, then the CLI.

numpy's and scipy's OpenBLAS pools otherwise spin against each other between calls
(bench/bench_blas.py measures it); the field kernels use numba's own threads.
``OPENBLAS_NUM_THREADS`` set by the user wins.
"""

from __future__ import annotations

import os

__all__ = ["main"]


def main(argv=None) -> int:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from jetsolve.cli import main as cli_main

    return cli_main(argv)
