"""A small background job manager: worker threads, progress with ETA, cancel, results on disk.

Work is a callable ``work(ctx) -> JobResult`` run in a worker thread; it reports
``ctx.progress(fraction)`` and polls ``ctx.should_stop()`` (raising
:class:`jetsolve.Cancelled` when told to stop); it writes its file in
``ctx.workdir``.  At most ``max_jobs`` jobs are kept: a new one evicts the
oldest finished job (and its files); when every kept job is still active the
submission is refused with :class:`JobsFull`.  One client (the host of the request
that submits, ``app.core.request_client``) may hold at most ``max_jobs_per_client``
active jobs, so that one client cannot take every slot (:class:`ClientJobsFull`).
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import queue
import secrets
import shutil
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from app.core.errors import Busy, Conflict, NotFound
from app.core.request_client import current_client
from jetsolve import Cancelled

logger = logging.getLogger("app.jobs")

#: Job states; the last three are final.
STATUSES = ("queued", "running", "done", "failed", "cancelled")
ACTIVE = ("queued", "running")
INTERNAL_ERROR = "internal error while running the job"
#: Active jobs one client may hold (of ``max_jobs``; fewer when ``max_jobs`` is smaller).
DEFAULT_JOBS_PER_CLIENT = 4


class JobNotFound(NotFound):
    """No job with that id (never existed, or evicted)."""

    def __init__(self, job_id: str) -> None:
        super().__init__(f"no job {job_id!r} (unknown, or removed)", path="/id")
        self.job_id = job_id


class JobsFull(Busy):
    """Every kept job is still active; try again later."""


class ClientJobsFull(JobsFull):
    """This client's jobs take all the slots one client may hold; try again later."""


class JobHasNoFile(Conflict):
    """The job is not done (queued, running, failed or cancelled): it has no file."""

    def __init__(self, snapshot: JobSnapshot) -> None:
        why = f": {snapshot.error}" if snapshot.error else ""
        super().__init__(
            f"job {snapshot.id!r} is {snapshot.status}, it has no file{why}", path="/id"
        )
        self.snapshot = snapshot


class ExpectedJobError(Exception):
    """A failure whose message is meant for the user (anything else is logged and hidden)."""


@dataclass(frozen=True)
class JobResult:
    """What a job produced: a file inside its workdir and a JSON-ready report."""

    path: Path
    filename: str
    media_type: str
    report: dict = field(default_factory=dict)


@dataclass(frozen=True)
class JobSnapshot:
    """A job's state at one moment (safe to hand to another thread)."""

    id: str
    kind: str
    status: str
    progress: float
    eta_seconds: float | None
    elapsed_seconds: float
    report: dict | None
    error: str | None
    filename: str | None
    cancel_requested: bool = False


class JobContext:
    """What a running job sees: its folder, a progress sink and the stop flag."""

    def __init__(self, job: _Job):
        self._job = job
        self.workdir = job.workdir

    def progress(self, fraction: float) -> None:
        self._job.progress = min(1.0, max(self._job.progress, float(fraction)))

    def should_stop(self) -> bool:
        return self._job.stop.is_set()


@dataclass
class _Job:
    id: str
    kind: str
    work: Callable[[JobContext], JobResult]
    workdir: Path
    client: str | None = None
    status: str = "queued"
    progress: float = 0.0
    created: float = 0.0
    started: float | None = None
    finished: float | None = None
    result: JobResult | None = None
    error: str | None = None
    stop: threading.Event = field(default_factory=threading.Event)


class JobManager:
    """Runs jobs in ``workers`` daemon threads and keeps at most ``max_jobs`` of them.

    Parameters
    ----------
    root : Path
        Folder for the jobs' files (one sub-folder per job), created if missing.
    max_jobs : int
        Most jobs kept, active and finished.
    workers : int
        Worker threads (jobs running at once).
    max_jobs_per_client : int, optional
        Most active (queued or running) jobs of one client; default
        ``min(DEFAULT_JOBS_PER_CLIENT, max_jobs)``. Jobs submitted outside a request
        (no client) are not counted.
    """

    def __init__(
        self,
        root: Path,
        *,
        max_jobs: int = 16,
        workers: int = 1,
        max_jobs_per_client: int | None = None,
        clock: Callable[[], float] = time.monotonic,
    ):
        if max_jobs < 1:
            raise ValueError(f"max_jobs must be >= 1, got {max_jobs}")
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        if max_jobs_per_client is None:
            max_jobs_per_client = min(DEFAULT_JOBS_PER_CLIENT, max_jobs)
        if max_jobs_per_client < 1:
            raise ValueError(f"max_jobs_per_client must be >= 1, got {max_jobs_per_client}")
        self.max_jobs_per_client = max_jobs_per_client
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        self.max_jobs = max_jobs
        self._clock = clock
        self._lock = threading.Lock()
        self._jobs: OrderedDict[str, _Job] = OrderedDict()
        self._queue: queue.Queue = queue.Queue()
        self._counter = itertools.count(1)
        self._threads = [
            threading.Thread(target=self._worker, name=f"jobs-{i}", daemon=True)
            for i in range(workers)
        ]
        for t in self._threads:
            t.start()

    # -- public --------------------------------------------------------------

    def submit(
        self, kind: str, work: Callable[[JobContext], JobResult], client: str | None = None
    ) -> JobSnapshot:
        """Queue ``work`` for ``client`` (default: the client of the request being served).

        Raises :class:`ClientJobsFull` when the client holds its share of active jobs,
        :class:`JobsFull` when no finished job can make room.
        """
        client = client if client is not None else current_client()
        with self._lock:
            if client is not None:
                held = sum(
                    1 for j in self._jobs.values() if j.client == client and j.status in ACTIVE
                )
                if held >= self.max_jobs_per_client:
                    raise ClientJobsFull(
                        f"client {client!r} has {held} jobs running or queued; one client may "
                        f"have at most {self.max_jobs_per_client} (of {self.max_jobs})"
                    )
            if len(self._jobs) >= self.max_jobs:
                finished = [j for j in self._jobs.values() if j.status not in ACTIVE]
                if not finished:
                    raise JobsFull(
                        f"{len(self._jobs)} jobs are still running or queued "
                        f"(the limit is {self.max_jobs})"
                    )
                self._remove(finished[0])
            job_id = f"{next(self._counter)}-{secrets.token_hex(6)}"
            workdir = self.root / job_id
            workdir.mkdir(parents=True)
            job = _Job(job_id, kind, work, workdir, client=client, created=self._clock())
            self._jobs[job_id] = job
            snapshot = self._snapshot(job)
        self._queue.put(job_id)
        return snapshot

    def get(self, job_id: str) -> JobSnapshot:
        with self._lock:
            return self._snapshot(self._find(job_id))

    def cancel(self, job_id: str) -> JobSnapshot:
        """Stop an active job (it ends as "cancelled"), or forget a finished one and its files."""
        with self._lock:
            job = self._find(job_id)
            if job.status == "queued":
                job.status, job.finished = "cancelled", self._clock()
                shutil.rmtree(job.workdir, ignore_errors=True)
            elif job.status == "running":
                job.stop.set()
            else:
                self._remove(job)
            return self._snapshot(job)

    def result(self, job_id: str) -> tuple[JobSnapshot, JobResult | None]:
        """The snapshot and, once the job is done, its result."""
        with self._lock:
            job = self._find(job_id)
            return self._snapshot(job), job.result if job.status == "done" else None

    def file(self, job_id: str) -> JobResult:
        """The result of a done job; :class:`JobHasNoFile` for any other state."""
        snapshot, result = self.result(job_id)
        if result is None:
            raise JobHasNoFile(snapshot)
        return result

    def wait(self, job_id: str, timeout: float = 30.0) -> JobSnapshot:
        """Block until the job is final or ``timeout`` seconds passed (for tests and the CLI)."""
        deadline = time.monotonic() + timeout
        while True:
            snap = self.get(job_id)
            if snap.status not in ACTIVE or time.monotonic() > deadline:
                return snap
            time.sleep(0.01)

    def shutdown(self, remove_files: bool = True) -> None:
        """Stop every job and the workers; delete the jobs' folders (and ``root`` if then empty)."""
        with self._lock:
            for job in self._jobs.values():
                job.stop.set()
        for _ in self._threads:
            self._queue.put(None)
        for t in self._threads:
            t.join(timeout=10)
        if remove_files:
            with self._lock:
                for job in list(self._jobs.values()):
                    self._remove(job)
            with contextlib.suppress(OSError):
                self.root.rmdir()  # only when empty: the folder may be the user's

    # -- internals -------------------------------------------------------------

    def _find(self, job_id: str) -> _Job:
        try:
            return self._jobs[job_id]
        except KeyError:
            raise JobNotFound(job_id) from None

    def _remove(self, job: _Job) -> None:
        self._jobs.pop(job.id, None)
        shutil.rmtree(job.workdir, ignore_errors=True)

    def _snapshot(self, job: _Job) -> JobSnapshot:
        now = self._clock()
        elapsed = 0.0 if job.started is None else (job.finished or now) - job.started
        eta = None
        if job.status == "running" and job.progress > 0:
            eta = elapsed * (1.0 - job.progress) / job.progress
        elif job.status == "done":
            eta = 0.0
        return JobSnapshot(
            id=job.id,
            kind=job.kind,
            status=job.status,
            progress=1.0 if job.status == "done" else job.progress,
            eta_seconds=eta,
            elapsed_seconds=elapsed,
            report=None if job.result is None else dict(job.result.report),
            error=job.error,
            filename=None if job.result is None else job.result.filename,
            cancel_requested=job.stop.is_set(),
        )

    def _worker(self) -> None:
        while True:
            job_id = self._queue.get()
            if job_id is None:
                return
            with self._lock:
                job = self._jobs.get(job_id)
                if job is None or job.status != "queued":
                    continue
                job.status, job.started = "running", self._clock()
            status, result, error = self._run(job)
            with self._lock:
                job.status, job.result, job.error, job.finished = (
                    status,
                    result,
                    error,
                    self._clock(),
                )
                if status != "done":
                    shutil.rmtree(job.workdir, ignore_errors=True)

    def _run(self, job: _Job) -> tuple[str, JobResult | None, str | None]:
        try:
            result = job.work(JobContext(job))
        except Cancelled:
            return "cancelled", None, None
        except ExpectedJobError as exc:
            return "failed", None, str(exc)
        except Exception:  # noqa: BLE001 - logged; the client gets a stable message
            logger.exception("job %s (%s) failed", job.id, job.kind)
            return "failed", None, INTERNAL_ERROR
        if job.stop.is_set():
            return "cancelled", None, None
        return "done", result, None


def snapshot_dict(snapshot: JobSnapshot) -> dict[str, Any]:
    """JSON-ready form with camelCase keys."""
    return {
        "id": snapshot.id,
        "kind": snapshot.kind,
        "status": snapshot.status,
        "progress": snapshot.progress,
        "etaSeconds": snapshot.eta_seconds,
        "elapsedSeconds": snapshot.elapsed_seconds,
        "report": snapshot.report,
        "error": snapshot.error,
        "filename": snapshot.filename,
        "cancelRequested": snapshot.cancel_requested,
    }
