"""The background job manager: progress and ETA, cancel, failures, bounded storage."""

import threading

import pytest

from app.jobs import ExpectedJobError, JobHasNoFile, JobManager, JobNotFound, JobResult, JobsFull
from jetsolve import Cancelled


@pytest.fixture
def manager(tmp_path):
    m = JobManager(tmp_path / "jobs", max_jobs=3, workers=1)
    yield m
    m.shutdown()


def writes(text="ok"):
    def work(ctx):
        path = ctx.workdir / "out.txt"
        path.write_text(text)
        ctx.progress(1.0)
        return JobResult(path, "out.txt", "text/plain", {"chars": len(text)})

    return work


def gated(gate: threading.Event, reached: threading.Event):
    """Reports half progress, then waits for the gate, polling should_stop."""

    def work(ctx):
        ctx.progress(0.5)
        reached.set()
        while not gate.wait(0.01):
            if ctx.should_stop():
                raise Cancelled("stopped")
        return writes()(ctx)

    return work


def test_a_job_runs_to_done_with_its_file_and_report(manager):
    snap = manager.submit("t", writes("hello"))
    done = manager.wait(snap.id)
    assert (done.status, done.progress, done.eta_seconds, done.report) == (
        "done",
        1.0,
        0.0,
        {"chars": 5},
    )
    snap, result = manager.result(snap.id)
    assert result.path.read_text() == "hello" and result.path.parent.parent == manager.root


def test_progress_and_eta_while_running(tmp_path):
    now = [100.0]
    manager = JobManager(tmp_path / "jobs", clock=lambda: now[0])
    gate, reached = threading.Event(), threading.Event()
    try:
        snap = manager.submit("t", gated(gate, reached))
        assert reached.wait(30)  # started at 100 s, now at half progress
        now[0] = 104.0
        running = manager.get(snap.id)
        assert (running.status, running.progress) == ("running", 0.5)
        # ETA = elapsed (1 - p) / p: with p = 1/2 it equals the elapsed time
        assert (running.elapsed_seconds, running.eta_seconds) == (4.0, 4.0)
        gate.set()
        done = manager.wait(snap.id)
        assert (done.status, done.elapsed_seconds, done.eta_seconds) == ("done", 4.0, 0.0)
    finally:
        manager.shutdown()


def test_cancel_a_running_job_removes_its_folder(manager):
    gate, reached = threading.Event(), threading.Event()
    snap = manager.submit("t", gated(gate, reached))
    assert reached.wait(5)
    assert manager.cancel(snap.id).cancel_requested
    final = manager.wait(snap.id)
    assert final.status == "cancelled" and not (manager.root / snap.id).exists()
    assert manager.result(snap.id)[1] is None
    with pytest.raises(JobHasNoFile, match="is cancelled, it has no file"):
        manager.file(snap.id)


def test_cancel_a_queued_job_never_runs_it(manager):
    gate, reached = threading.Event(), threading.Event()
    first = manager.submit("t", gated(gate, reached))
    ran = []
    second = manager.submit("t", lambda ctx: ran.append(1))
    assert manager.cancel(second.id).status == "cancelled"
    gate.set()
    manager.wait(first.id)
    assert manager.wait(second.id).status == "cancelled" and ran == []


def test_failures_expected_and_unexpected(manager):
    def expected(ctx):
        raise ExpectedJobError("bounds are wrong")

    def unexpected(ctx):
        raise ZeroDivisionError("secret detail")

    a = manager.wait(manager.submit("t", expected).id)
    b = manager.wait(manager.submit("t", unexpected).id)
    assert (a.status, a.error) == ("failed", "bounds are wrong")
    assert b.status == "failed" and "secret" not in b.error and b.error


def test_bounded_evicts_oldest_finished_and_refuses_when_all_active(manager):
    ids = [manager.submit("t", writes()).id for _ in range(3)]
    for i in ids:
        manager.wait(i)
    newer = manager.submit("t", writes())
    with pytest.raises(JobNotFound):
        manager.get(ids[0])
    assert not (manager.root / ids[0]).exists()
    manager.wait(newer.id)
    gates = [(threading.Event(), threading.Event()) for _ in range(3)]
    active = [manager.submit("t", gated(*g)) for g in gates]
    with pytest.raises(JobsFull, match="limit is 3"):
        manager.submit("t", writes())
    for gate, _ in gates:
        gate.set()
    for snap in active:
        assert manager.wait(snap.id).status == "done"


def test_delete_a_finished_job_forgets_it(manager):
    snap = manager.submit("t", writes())
    manager.wait(snap.id)
    manager.cancel(snap.id)
    with pytest.raises(JobNotFound):
        manager.get(snap.id)
    assert not (manager.root / snap.id).exists()


@pytest.mark.parametrize(
    "kwargs, message", [(dict(max_jobs=0), "max_jobs"), (dict(workers=0), "workers")]
)
def test_bad_parameters(tmp_path, kwargs, message):
    with pytest.raises(ValueError, match=message):
        JobManager(tmp_path, **kwargs)


def test_shutdown_removes_only_the_jobs_folders(tmp_path):
    root = tmp_path / "shared"
    root.mkdir()
    (root / "keep.txt").write_text("not ours")
    m = JobManager(root, max_jobs=2)
    snap = m.submit("t", writes())
    m.wait(snap.id)
    m.shutdown()
    assert sorted(p.name for p in root.iterdir()) == ["keep.txt"]
