"""Run a per-frame task over a sequence of files on a Dask cluster, resumable and fault tolerant.

The frames still to do are cut into lanes (``lanes.plan_lanes``): frames that one runner
computes in turn, each starting from the output of the frame it computed before (a warm start:
the task reads that output back with ``FrameTask.load``); by default two lanes work each span of
frames from both ends and meet where the costs put them. Every frame is one Dask task, and a
lane's next frame is submitted when the one before it finishes, so a worker killed mid-run loses
only the frame it was computing: the scheduler runs it again elsewhere, and a frame whose output
was already written is found up to date and not redone.

A frame whose output is up to date (``manifest.up_to_date``: same input bytes, same options,
output intact) is skipped without starting a cluster when every frame is. A failing frame
(unreadable, another grid, a fit that fails, a worker that keeps dying on it) is reported with
its error and the others go on; its lane goes on from scratch. At the end ``report.json``
lists every frame: input, output, status, bytes, seconds, worker, error or the task's metrics.

Frames usually come one per input file. With ``frames=`` they are numbered frames of inputs
that may repeat (a sequence sampled from one scene file): the task names each frame's output
by ``output_name(source, frame)`` and computes it by ``run(source, target, previous,
frame=frame)``, and the frame's up-to-date check still hashes its input file's bytes.
"""

from __future__ import annotations

import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from jetsolve.cluster.connection import CONNECT_TIMEOUT, open_client
from jetsolve.cluster.lanes import LaneCursor, plan_lanes
from jetsolve.cluster.manifest import (
    file_sha256,
    options_sha256,
    remove_stale_temporaries,
    sidecar_path,
    sidecar_record,
    up_to_date,
    write_atomically,
    write_json_atomically,
)

__all__ = [
    "FrameJob",
    "FrameOutcome",
    "FrameTask",
    "RunReport",
    "run_frame",
    "run_frames",
]

REPORT_NAME = "report.json"


class FrameTask(Protocol):
    """What the engine runs per frame; an instance is pickled to the workers.

    ``kind`` names the task in sidecars and reports; ``fingerprint()`` is every option the
    outputs depend on (JSON), hashed into the sidecars (with numbered frames, every option that
    a frame's content depends on besides its number); ``prepare(sources)`` runs once on the
    client before any frame is submitted (e.g. to read the first frame's grid) and returns the
    task to run; ``run(source, target, previous)`` computes one frame, writes ``target`` (a
    temporary name that the engine renames) and returns its metrics (JSON); ``previous`` is
    ``load(output)`` of the frame its lane computed before it (a neighbour on either side),
    or None.
    """

    kind: str

    def fingerprint(self) -> dict: ...

    def output_name(self, source: Path) -> str: ...

    def prepare(self, sources: Sequence[Path]) -> FrameTask: ...

    def run(self, source: Path, target: Path, previous) -> dict: ...

    def load(self, output: Path): ...


@dataclass(frozen=True)
class FrameJob:
    index: int
    source: Path
    output: Path
    #: The frame's number when the run numbers its frames (``run_frames(frames=...)``).
    frame: int | None = None


@dataclass(frozen=True)
class FrameOutcome:
    """One frame's result: ``status`` is "written", "skipped" (up to date) or "failed"."""

    index: int
    input: str
    output: str
    status: str
    bytes: int | None = None
    seconds: float | None = None
    worker: str | None = None
    error: str | None = None
    #: The output this frame started from (a warm start), or None.
    started_from: str | None = None
    metrics: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status != "failed"

    def to_dict(self) -> dict:
        return {
            "input": self.input,
            "output": self.output,
            "status": self.status,
            "bytes": self.bytes,
            "seconds": self.seconds,
            "worker": self.worker,
            "startedFrom": self.started_from,
            "error": self.error,
            "metrics": self.metrics,
        }


@dataclass
class RunReport:
    task: str
    options: dict
    cluster: str
    workers: int
    chain_length: int
    seconds: float
    frames: list

    def count(self, status: str) -> int:
        return sum(1 for f in self.frames if f.status == status)

    @property
    def failures(self) -> list:
        return [f for f in self.frames if f.status == "failed"]

    def to_dict(self) -> dict:
        return {
            "task": self.task,
            "options": self.options,
            "cluster": self.cluster,
            "workers": self.workers,
            "chainLength": self.chain_length,
            "seconds": self.seconds,
            "frames": len(self.frames),
            "written": self.count("written"),
            "skipped": self.count("skipped"),
            "failed": self.count("failed"),
            "results": [f.to_dict() for f in self.frames],
        }


def _message(exc: BaseException) -> str:
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _worker_address() -> str | None:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return None


def _outcome_from_sidecar(job: FrameJob, side: dict, run_id: str | None = None) -> FrameOutcome:
    """A frame found up to date: "skipped", or "written" if this run wrote it (its result was
    lost with a worker, and the scheduler asked for the frame again)."""
    return FrameOutcome(
        job.index,
        str(job.source),
        str(job.output),
        "written" if run_id and side.get("run") == run_id else "skipped",
        bytes=side.get("outputBytes"),
        seconds=side.get("seconds"),
        worker=side.get("worker"),
        started_from=side.get("startedFrom"),
        metrics=side.get("metrics") or {},
    )


def run_frame(
    task: FrameTask, job: FrameJob, options_sha: str, previous, run_id: str = ""
) -> FrameOutcome:
    """One frame, on a worker: skip it if up to date, else run the task and write the output
    and its sidecar (which names ``run_id``) atomically. The frame's own errors are returned
    as a failed outcome, not raised."""
    started = time.perf_counter()
    worker = _worker_address()
    try:
        input_sha = file_sha256(job.source)
        side = up_to_date(job.output, task.kind, input_sha, options_sha)
        if side is not None:  # written before this task was lost with its worker
            return _outcome_from_sidecar(job, side, run_id)
        prior = started_from = None
        if isinstance(previous, FrameOutcome) and previous.ok:
            try:
                prior = task.load(Path(previous.output))
            except Exception:  # an unreadable predecessor only costs the warm start
                prior = None
            started_from = Path(previous.output).name if prior is not None else None
        numbered = {} if job.frame is None else {"frame": job.frame}
        metrics = write_atomically(
            job.output, lambda tmp: task.run(job.source, tmp, prior, **numbered)
        )
        outcome = FrameOutcome(
            job.index,
            str(job.source),
            str(job.output),
            "written",
            bytes=job.output.stat().st_size,
            seconds=time.perf_counter() - started,
            worker=worker,
            started_from=started_from,
            metrics=dict(metrics or {}),
        )
        record = sidecar_record(
            task_kind=task.kind,
            source=job.source,
            input_sha=input_sha,
            options_sha=options_sha,
            output=job.output,
            outcome={
                "run": run_id,
                "seconds": outcome.seconds,
                "worker": worker,
                "startedFrom": started_from,
                "metrics": outcome.metrics,
            },
        )
        write_json_atomically(sidecar_path(job.output), record)
        return outcome
    except MemoryError:
        raise  # let the scheduler retry it (retries=), possibly on a worker with more room
    except Exception as exc:
        return FrameOutcome(
            job.index,
            str(job.source),
            str(job.output),
            "failed",
            seconds=time.perf_counter() - started,
            worker=worker,
            error=_message(exc),
        )


def _jobs(task: FrameTask, sources: Sequence, outdir: Path, frames=None) -> list[FrameJob]:
    if frames is not None and len(frames) != len(sources):
        raise ValueError(f"{len(frames)} frame numbers for {len(sources)} inputs")
    jobs, seen = [], {}
    for index, source in enumerate(sources):
        source = Path(source)
        frame = None if frames is None else int(frames[index])
        name = task.output_name(source, *(() if frame is None else (frame,)))
        if name in seen:
            raise ValueError(f"{seen[name]} and {source} would both write {outdir / name}")
        seen[name] = source
        output = outdir / name
        if output.resolve() == source.resolve():
            raise ValueError(
                f"{source} would be overwritten by its output: write to another folder"
            )
        jobs.append(FrameJob(index, source, output, frame))
    if not jobs:
        raise ValueError("no input frames")
    return jobs


def _up_to_date_outcomes(jobs, kind: str, options_sha: str) -> dict:
    done, shas = {}, {}
    for job in jobs:
        try:
            if job.source not in shas:  # numbered frames share their input
                shas[job.source] = file_sha256(job.source)
            input_sha = shas[job.source]
        except OSError:
            continue  # the worker reports why it cannot be read
        side = up_to_date(job.output, kind, input_sha, options_sha)
        if side is not None:
            done[job.index] = _outcome_from_sidecar(job, side)
    return done


def run_frames(
    task: FrameTask,
    sources: Sequence,
    outdir,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    chain_length: int | None = None,
    retries: int = 2,
    connect_timeout: float = CONNECT_TIMEOUT,
    kernel_threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    report_name: str = REPORT_NAME,
    frames: Sequence[int] | None = None,
) -> RunReport:
    """Run ``task`` over ``sources`` into ``outdir``; returns (and writes) the report.

    ``scheduler``: address of an existing Dask scheduler (nothing is started), or None for a
    LocalCluster of ``workers`` processes (default one per core). ``chain_length``: fixed chains
    of that many frames (1: every frame starts cold; default: ``lanes.plan_lanes``' spans).
    ``kernel_threads``: numba threads of each local worker (default: the cores shared equally).
    ``progress(done, total)`` is called as frames finish, over the frames that were not up to
    date. ``frames``: the number of each source's frame, when the frames are numbered (see the
    module's docstring).
    """
    started = time.perf_counter()
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    jobs = _jobs(task, sources, outdir, frames)
    options = task.fingerprint()
    options_sha = options_sha256(task.kind, options)
    done = _up_to_date_outcomes(jobs, task.kind, options_sha)
    report_path = outdir / report_name
    if len(done) == len(jobs):
        report = RunReport(task.kind, options, "none (every frame up to date)", 0, 0, 0.0, [])
        report.frames = [done[job.index] for job in jobs]
        report.seconds = time.perf_counter() - started
        if not report_path.exists():
            write_json_atomically(report_path, report.to_dict())
        return report
    remove_stale_temporaries(outdir, [job.output for job in jobs if job.index not in done])
    task = task.prepare([job.source for job in jobs])
    try:
        with open_client(
            scheduler, workers, connect_timeout=connect_timeout, kernel_threads=kernel_threads
        ) as connection:
            lanes, length = plan_lanes(jobs, done, connection.workers, chain_length)
            results = _run_lanes(
                connection.client,
                task,
                lanes,
                options_sha,
                retries,
                progress,
                len(jobs) - len(done),
            )
    finally:  # also when interrupted: the local workers stopped mid-write leave temporaries
        remove_stale_temporaries(outdir, [job.output for job in jobs])
    frames = [done.get(job.index) or results[job.index] for job in jobs]
    report = RunReport(
        task.kind,
        options,
        connection.description,
        connection.workers,
        length,
        time.perf_counter() - started,
        frames,
    )
    write_json_atomically(report_path, report.to_dict())
    return report


def _run_lanes(client, task, lanes, options_sha, retries, progress, total) -> dict:
    """Submit every lane's first frame, then each lane's next frame as the one before it
    finishes; one outcome per pending frame."""
    from distributed import as_completed

    run_id = uuid.uuid4().hex
    completed = as_completed(loop=client.loop)
    cursor, place = LaneCursor(lanes), {}

    def submit(lane: int, position: int, job: FrameJob, previous) -> None:
        future = client.submit(
            run_frame,
            task,
            job,
            options_sha,
            previous,
            run_id,
            key=f"{task.kind}-{run_id[:12]}-frame-{job.index}",
            retries=retries,
            pure=False,
        )
        place[future.key] = (lane, position, job)
        completed.add(future)

    for lane, position, job in cursor.start():
        submit(lane, position, job, lanes[lane].previous)
    results = {}
    if progress is not None:
        progress(0, total)
    for future in completed:
        lane, position, job = place.pop(future.key)
        # a task that itself erred (its workers kept dying) fails its frame; the lane goes on
        # from scratch
        outcome = future.result() if future.status == "finished" else _lost(job, future)
        results[job.index] = outcome
        following = cursor.after(lane, position)
        if following is not None:
            submit(lane, position + 1, following, outcome)
        if progress is not None:
            progress(len(results), total)
    return results


def _lost(job: FrameJob, future) -> FrameOutcome:
    """The outcome of a frame whose task itself erred (e.g. its workers kept dying)."""
    try:
        error = _message(future.exception())
    except Exception as exc:  # a cancelled future has no exception to give
        error = _message(exc)
    return FrameOutcome(job.index, str(job.source), str(job.output), "failed", error=error)
