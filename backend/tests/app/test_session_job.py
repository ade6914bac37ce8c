"""A session job run directly (no socket): its messages, and the numba threads its kernels get."""

import threading

import numba
import pytest

from app.session.job import KERNEL_THREADS, Job
from jetsolve import PreviewSettings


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


class WatchedStop(threading.Event):
    """A job's stop event that tells when the job waits on it (the hold before a full pass)."""

    def __init__(self) -> None:
        super().__init__()
        self.waits: list[float | None] = []
        self.waiting = threading.Event()

    def wait(self, timeout: float | None = None) -> bool:
        self.waits.append(timeout)
        self.waiting.set()
        return super().wait(timeout)


def _job(doc: dict, max_particles: int = 100, received: float = 0.0, **options) -> Job:
    return Job(
        revision=1,
        doc=doc,
        max_particles=max_particles,
        settings=PreviewSettings(max_lines=20, field="grid"),
        coarse_count=4,
        batch_size=8,
        received=received,
        dropped=lambda: 0,
        **options,
    )


def _pass_of(payload) -> str:
    """ "coarse" or "full" for a batch (byte 7 of its header, session-binary.md), else the type."""
    if isinstance(payload, bytes):
        return "coarse" if payload[7] == 0 else "full"
    return payload["type"] if isinstance(payload, dict) else "solve"


@pytest.mark.parametrize("dim", [2, 3])
def test_a_held_full_pass_waits_for_a_newer_revision_and_never_starts_when_stopped(dim):
    # unheld first: the same job goes straight on to its full pass (and its kernels are compiled)
    kinds, unheld = [], _job(_scene(dim), stop=WatchedStop())
    unheld.run(lambda revision, payload: kinds.append(_pass_of(payload)))
    assert kinds[1] == "coarse" and "full" in kinds and kinds[-1] == "done"
    assert unheld.stop.waits == []

    held = []
    job = _job(_scene(dim), hold_full_s=60.0, stop=WatchedStop())
    worker = threading.Thread(target=job.run, args=(lambda r, p: held.append(_pass_of(p)),))
    worker.start()
    assert job.stop.waiting.wait(30.0), "the job never held its full pass"
    # waiting for a newer revision, after the coarse batch and before any line of the full pass
    assert job.stop.waits == [60.0] and held == ["solve", "coarse"] and worker.is_alive()
    job.stop.set()  # the newer revision
    worker.join(30.0)
    assert not worker.is_alive() and held == ["solve", "coarse"] and not job.finished


@pytest.mark.parametrize("dim", [2, 3])
def test_a_job_stopped_after_its_first_batch_sends_nothing_more(dim):
    sent = []
    job = _job(_scene(dim))

    def emit(revision, payload):
        sent.append(_pass_of(payload))
        if isinstance(payload, bytes):
            job.stop.set()  # a newer revision arrives as the coarse batch goes out

    job.run(emit)
    assert sent == ["solve", "coarse"] and not job.finished


def test_done_reports_the_time_since_the_message_arrived_on_the_jobs_clock():
    messages = []
    job = _job(_scene(2), received=10.0, clock=lambda: 10.25)
    job.run(lambda revision, payload: messages.append(payload))
    done = messages[-1]
    assert done["type"] == "done" and done["elapsedMs"] == 250.0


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
