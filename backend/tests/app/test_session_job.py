"""A session job run directly (no socket): its messages, and the numba threads its kernels get."""

import time

import numba
import pytest

from app.session.job import KERNEL_THREADS, Job
from jetsolve.preview import PreviewSettings


def _scene(dim: int) -> dict:
    particles = [
        {"position": [0.5 * k - 1.0] + [0.3 * (k % 3)] * (dim - 1), "sigma": 0.6, "order": 0,
         "momentum": [1.0] + [0.5] * (dim - 1)}
        for k in range(5)
    ]
    return {"schemaVersion": 1, "dim": dim, "kernel": {"a": 1.0},
            "bounds": {"min": [-3.0] * dim, "max": [3.0] * dim}, "particles": particles, "elements": []}


def _job(doc: dict, max_particles: int = 100) -> Job:
    return Job(revision=1, doc=doc, max_particles=max_particles, settings=PreviewSettings(max_lines=20, field="grid"),
               coarse_count=4, batch_size=8, received=time.perf_counter(), dropped=lambda: 0)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_job_runs_its_kernels_on_the_threads_of_its_dimension_and_restores_them(dim):
    before = numba.get_num_threads()
    threads_at_emit = []
    kinds = []

    def emit(revision, payload):
        threads_at_emit.append(numba.get_num_threads())
        kinds.append(payload["type"] if isinstance(payload, dict) else type(payload).__name__)

    job = _job(_scene(dim))
    job.run(emit)
    assert job.finished and kinds[0] == "solve" and kinds[-1] == "done" and "bytes" in kinds
    want = KERNEL_THREADS[dim] or numba.config.NUMBA_NUM_THREADS
    assert set(threads_at_emit) == {min(want, before)}
    assert numba.get_num_threads() == before


def test_a_job_failing_inside_its_kernels_threads_restores_them():
    before = numba.get_num_threads()
    doc = _scene(2)
    # 50 samples, over the job's limit of 2: refused after parsing, inside the kernels' threads
    ring = {"id": "ring", "type": "circle", "order": 0, "center": [0.0, 0.0], "radius": 1.0, "sigma": 0.3,
            "sampling": {"count": 50}}
    doc["elements"] = [ring]
    messages = []
    job = _job(doc, max_particles=2)
    job.run(lambda revision, payload: messages.append(payload))
    assert [m["type"] for m in messages] == ["error"] and "limit" in messages[0]["message"]
    assert numba.get_num_threads() == before
