"""A session job run directly (no socket): its messages, and the numba threads its kernels get."""

import threading
import time

import numba
import pytest

from app.session.job import KERNEL_THREADS, Job
from jetsolve.trace.scene_lines import PreviewSettings


def _scene(dim: int) -> dict:
    particles = [
        {
            "position": [0.5 * k - 1.0] + [0.3 * (k % 3)] * (dim - 1),
            "sigma": 0.6,
            "order": 0,
            "momentum": [1.0] + [0.5] * (dim - 1),
        }
        for k in range(5)
    ]
    return {
        "schemaVersion": 1,
        "dim": dim,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-3.0] * dim, "max": [3.0] * dim},
        "particles": particles,
        "elements": [],
    }


def _job(doc: dict, max_particles: int = 100, hold_full_s: float = 0.0) -> Job:
    return Job(
        revision=1,
        doc=doc,
        max_particles=max_particles,
        settings=PreviewSettings(max_lines=20, field="grid"),
        coarse_count=4,
        batch_size=8,
        received=time.perf_counter(),
        dropped=lambda: 0,
        hold_full_s=hold_full_s,
    )


def _pass_of(payload) -> str:
    """ "coarse" or "full" for a batch (byte 7 of the header, session-binary.md), else the message type."""
    if isinstance(payload, bytes):
        return "coarse" if payload[7] == 0 else "full"
    return payload["type"] if isinstance(payload, dict) else "solve"


@pytest.mark.parametrize("dim", [2, 3])
def test_a_held_full_pass_waits_for_a_newer_revision_and_never_starts_when_stopped(dim):
    # unheld first: the same job goes straight on to its full pass (and its kernels are compiled)
    kinds = []
    _job(_scene(dim)).run(lambda revision, payload: kinds.append(_pass_of(payload)))
    assert kinds[1] == "coarse" and "full" in kinds and kinds[-1] == "done"

    held, coarse_sent = [], threading.Event()

    def emit(revision, payload):
        held.append(_pass_of(payload))
        if held[-1] == "coarse":
            coarse_sent.set()

    job = _job(_scene(dim), hold_full_s=60.0)
    worker = threading.Thread(target=job.run, args=(emit,))
    worker.start()
    assert coarse_sent.wait(30.0)
    time.sleep(0.5)  # an unheld job has sent its full pass by now
    assert held == ["solve", "coarse"] and worker.is_alive()
    job.stop.set()  # the newer revision
    worker.join(5.0)
    assert not worker.is_alive() and held == ["solve", "coarse"] and not job.finished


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
    ring = {
        "id": "ring",
        "type": "circle",
        "order": 0,
        "center": [0.0, 0.0],
        "radius": 1.0,
        "sigma": 0.3,
        "sampling": {"count": 50},
    }
    doc["elements"] = [ring]
    messages = []
    job = _job(doc, max_particles=2)
    job.run(lambda revision, payload: messages.append(payload))
    assert [m["type"] for m in messages] == ["error"] and "limit" in messages[0]["message"]
    assert numba.get_num_threads() == before
