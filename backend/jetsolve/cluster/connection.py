"""The cluster a sequence runs on: a LocalCluster of our own, or an existing scheduler's.

Without an address, a LocalCluster of worker processes (one thread each, one per core by
default) is started for the run and stopped after it; the compiled kernels of each worker get
an equal share of the cores, and the workers keep glibc's own malloc tuning
(``PLAIN_ALLOCATOR``). With an address, the scheduler there is used as it is: nothing is
started, and a scheduler that does not answer within the timeout (or has no workers) is an
error naming the address.
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterator
from dataclasses import dataclass

__all__ = [
    "CONNECT_TIMEOUT",
    "PLAIN_ALLOCATOR",
    "ClusterUnavailable",
    "Connection",
    "local_worker_env",
    "open_client",
]

#: Seconds to wait for a scheduler to answer, and then for its first worker.
CONNECT_TIMEOUT = 10.0

#: Dask's nanny starts its workers with ``MALLOC_TRIM_THRESHOLD_=65536`` so that they give freed
#: memory back sooner. Setting any malloc threshold turns off glibc's adaptive mmap threshold:
#: every array over 128 kB is then mapped afresh and its pages faulted in again, a large share
#: of a fit's time (docs/performance.md, Sequences). The local workers go without it, as the
#: command itself does; workers of another cluster keep what their nanny gives them.
PLAIN_ALLOCATOR = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}


class ClusterUnavailable(OSError):
    """No scheduler answers at the address given, or it has no workers."""


@dataclass(frozen=True)
class Connection:
    """A connected ``distributed.Client``, what it is connected to and its worker count."""

    client: object
    description: str
    workers: int


def local_worker_env(workers: int, kernel_threads: int | None = None) -> dict:
    """Environment of a local worker process: numba's threads, by default its equal share of
    the cores (the compiled kernels would otherwise each use every core)."""
    threads = kernel_threads or max(1, (os.cpu_count() or 1) // max(1, workers))
    return {"NUMBA_NUM_THREADS": str(threads)}


@contextlib.contextmanager
def open_client(
    scheduler: str | None = None,
    workers: int | None = None,
    *,
    connect_timeout: float = CONNECT_TIMEOUT,
    kernel_threads: int | None = None,
) -> Iterator[Connection]:
    """A client of the scheduler at ``scheduler``, or of a LocalCluster of ``workers``
    (``kernel_threads``: numba threads per local worker, default its share of the cores)."""
    import dask
    from distributed import Client, LocalCluster

    if workers is not None and workers < 1:
        raise ValueError(f"--workers must be >= 1, got {workers}")
    if scheduler:
        if workers is not None:
            raise ValueError(
                "--workers sizes the local cluster; the cluster at --scheduler has its own workers"
            )
        client = _connect(Client, scheduler, connect_timeout)
        with client:
            yield Connection(
                client, f"scheduler {scheduler}", _worker_count(client, scheduler, connect_timeout)
            )
        return
    count = workers or os.cpu_count() or 1
    with (
        dask.config.set(PLAIN_ALLOCATOR),  # read as the nannies start, before the workers spawn
        LocalCluster(
            n_workers=count,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.CRITICAL,  # a frame's failure is reported with the frame
            env=local_worker_env(count, kernel_threads),
        ) as cluster,
        Client(cluster, set_as_default=False) as client,
    ):
        yield Connection(client, f"LocalCluster of {count} worker processes", count)


def _connect(client_class, scheduler: str, timeout: float):
    try:
        return client_class(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise ClusterUnavailable(
            f"no Dask scheduler answers at {scheduler} (waited {timeout:g} s: {exc}); start one "
            "with `dask scheduler` and its workers with `dask worker ADDRESS`, or leave out "
            "--scheduler to run on a cluster of this machine's cores"
        ) from None


def _worker_count(client, scheduler: str, timeout: float) -> int:
    """The scheduler's workers, after waiting up to ``timeout`` seconds for the first one."""
    count = len(client.scheduler_info().get("workers", {}))
    if count:
        return count
    try:
        client.wait_for_workers(1, timeout=timeout)
    except (TimeoutError, OSError):
        raise ClusterUnavailable(
            f"the Dask scheduler at {scheduler} has no workers: start some with "
            f"`dask worker {scheduler}`"
        ) from None
    return max(1, len(client.scheduler_info().get("workers", {})))
