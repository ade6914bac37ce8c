"""A real two-worker LocalCluster (worker processes), shared by the tests of this folder.

A worker may tolerate one death of the task it runs (a frame killed twice is the frame's
failure), and the cluster is back to two workers before each test that uses it.
"""

import logging

import dask
import pytest

from jetsolve.cluster.connection import PLAIN_ALLOCATOR


@pytest.fixture(scope="session")
def _cluster():
    from distributed import Client, LocalCluster

    with (
        # as the command's own clusters: no nanny malloc threshold, in the workers or in this
        # process (a nanny sets its workers' variables here before it spawns them)
        dask.config.set({"distributed.scheduler.allowed-failures": 1, **PLAIN_ALLOCATOR}),
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
            env={"NUMBA_NUM_THREADS": "1"},
        ) as cluster,
        Client(cluster, set_as_default=False) as client,
    ):
        yield cluster, client


@pytest.fixture
def scheduler(_cluster):
    """The address of the shared cluster, with its two workers up."""
    cluster, client = _cluster
    client.wait_for_workers(2, timeout=180)  # a killed worker restarts (slowly on a busy machine)
    return cluster.scheduler_address
