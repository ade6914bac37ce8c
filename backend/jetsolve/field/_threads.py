"""Threads of the compiled kernels: a per-thread count, and one caller at a time in the pool.

numba's workqueue threading layer is not re-entrant, so every parallel kernel of the field
(and of the tracer) runs under ``_CALL_LOCK``; ``one_caller`` also hands out one iteration per
work item (``set_parallel_chunksize(1)``), as the kernels' work items are already coarse.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator

import numba

__all__ = ["_CALL_LOCK", "kernel_threads", "one_caller"]

_CALL_LOCK = threading.Lock()  # the workqueue threading layer is not re-entrant


@contextlib.contextmanager
def kernel_threads(count: int | None) -> Iterator[None]:
    """Run the calling thread's parallel kernels on at most ``count`` threads (None: all).

    numba's thread count is per calling thread, so other threads are not affected;
    the previous count comes back on exit.
    """
    if count is None:
        yield
        return
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"count must be an integer >= 1 or None, got {count!r}")
    previous = numba.get_num_threads()
    numba.set_num_threads(min(count, numba.config.NUMBA_NUM_THREADS))
    try:
        yield
    finally:
        numba.set_num_threads(previous)


@contextlib.contextmanager
def one_caller() -> Iterator[None]:
    """Hold ``_CALL_LOCK`` with a parallel chunk size of 1; the previous size comes back."""
    with _CALL_LOCK:
        previous = numba.set_parallel_chunksize(1)
        try:
            yield
        finally:
            numba.set_parallel_chunksize(previous)
