"""Sequence projections: every frame of a folder on the server's disk fitted to .jetz files.

The folder (and the output folder, by default ``<folder>/jetz``) must lie inside the configured
sequence root (``Settings.sequence_root``, symlinks resolved): a path outside it is refused
naming it. The job runs ``jetsolve project FRAME... --ratio R -o OUTPUT/`` as a child process,
so the Dask cluster it starts (or the scheduler of ``Settings.sequence_scheduler``) lives and
dies with the job, never in the server. Its progress is the command's one line per frame on
stderr; cancel interrupts it (the frames written so far stay, and a later job skips them, as a
rerun of the command does), and the child's process group is killed if it does not stop.
The job's result and report are the run's ``report.json``: per frame the input, output,
status, bytes, seconds, worker, error and fit metrics, with the counts written, skipped and
failed (a failed frame does not fail the job; it is listed).
"""

from __future__ import annotations

import contextlib
import fnmatch
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path

from app.core.errors import Invalid, NotFound
from app.core.settings import Settings
from app.jobs import ExpectedJobError, JobContext, JobManager, JobResult, JobSnapshot
from jetsolve import Cancelled

#: The field files a sequence folder's frames may be (as ``jetsolve project`` reads them).
FRAME_SUFFIXES = (".npz", ".vti", ".vdb", ".fga", ".vf")
#: Most frames one job takes (each one is an argument of the command).
MAX_FRAMES = 5000
DEFAULT_OUTPUT = "jetz"
REPORT_NAME = "report.json"
#: Seconds an interrupted run has to stop its cluster before its process group is killed.
STOP_GRACE_SECONDS = 30.0
_POLL_SECONDS = 0.2
_PROGRESS = re.compile(r"(\d+)/(\d+) frames")
_ERROR_PREFIX = "jetsolve: error: "


@dataclass(frozen=True)
class SequencePlan:
    """What a job projects: the frames, where to, and how (relative names for the report)."""

    folder: Path
    output: Path
    frames: tuple
    ratio: float
    label: str
    output_label: str


def inside_root(root: Path, value: str, where: str) -> Path:
    """``value`` (relative to ``root``, or absolute) resolved; :class:`Invalid` at ``where``
    when it lies outside ``root``."""
    if "\x00" in value:
        raise Invalid(f"{where[1:]} must not contain NUL characters", path=where)
    base = root.resolve()
    target = (base / value).resolve()
    if target != base and base not in target.parents:
        raise Invalid(
            f"{where[1:]} {value!r} is outside the sequence root (JETFIELD_SEQUENCE_ROOT): "
            "give a folder inside it, relative to it",
            path=where,
        )
    return target


def _relative(root: Path, path: Path) -> str:
    return str(path.relative_to(root.resolve())) or "."


def plan(
    settings: Settings, folder: str, ratio: float, output: str | None, pattern: str
) -> SequencePlan:
    """Check the request against the disk: the folder, its frames, the output folder."""
    if not (math.isfinite(ratio) and ratio > 1):
        raise Invalid(f"ratio must be a number > 1, got {ratio:g}", path="/ratio")
    if "/" in pattern or "\\" in pattern or pattern in ("", ".", ".."):
        raise Invalid(f"pattern must be a file name pattern, got {pattern!r}", path="/pattern")
    root = settings.sequence_root
    source = inside_root(root, folder, "/folder")
    if not source.is_dir():
        raise NotFound(f"no folder {folder!r} in the sequence root", path="/folder")
    out_value = output if output is not None else str(Path(folder) / DEFAULT_OUTPUT)
    target = inside_root(root, out_value, "/output")
    if target.exists() and not target.is_dir():
        raise Invalid(f"output {out_value!r} is a file, not a folder", path="/output")
    frames = tuple(
        sorted(
            p
            for p in source.iterdir()
            if p.is_file()
            and p.suffix.lower() in FRAME_SUFFIXES
            and fnmatch.fnmatchcase(p.name, pattern)
        )
    )
    if not frames:
        raise Invalid(
            f"folder {folder!r} holds no frame matching {pattern!r} ({', '.join(FRAME_SUFFIXES)})",
            path="/folder",
        )
    if len(frames) > MAX_FRAMES:
        raise Invalid(
            f"folder {folder!r} holds {len(frames):,} frames; one job takes at most "
            f"{MAX_FRAMES:,} (narrow it with pattern)",
            path="/folder",
        )
    return SequencePlan(
        source, target, frames, float(ratio), _relative(root, source), _relative(root, target)
    )


def jetsolve_command() -> list[str]:
    """The ``jetsolve`` console script of this Python (the one the server runs in)."""
    script = Path(sys.executable).with_name("jetsolve")
    found = str(script) if script.exists() else shutil.which("jetsolve")
    if not found:
        raise ExpectedJobError("the jetsolve command is not installed beside the server's Python")
    return [found]


def command(job: SequencePlan, settings: Settings) -> list[str]:
    args = [*jetsolve_command(), "project", *map(str, job.frames)]
    args += ["--ratio", repr(job.ratio), "-o", f"{job.output}{os.sep}"]
    if settings.sequence_scheduler:
        args += ["--scheduler", settings.sequence_scheduler]
    elif settings.sequence_workers is not None:
        args += ["--workers", str(settings.sequence_workers)]
    return args


class _Output:
    """Reads the child's stdout and stderr in threads (neither pipe may fill up); stderr's
    progress lines go to ``progress``."""

    def __init__(self, proc: subprocess.Popen, progress) -> None:
        self.stdout: list[str] = []
        self.stderr: deque = deque(maxlen=50)
        self._threads = [
            threading.Thread(target=self._read, args=(proc.stdout, self.stdout.append, None)),
            threading.Thread(target=self._read, args=(proc.stderr, self.stderr.append, progress)),
        ]
        for t in self._threads:
            t.daemon = True
            t.start()

    @staticmethod
    def _read(stream, keep, progress) -> None:
        for line in stream:
            line = line.rstrip("\n")
            match = _PROGRESS.search(line) if progress is not None else None
            if match and int(match.group(2)) > 0:
                progress(int(match.group(1)) / int(match.group(2)))
            else:
                keep(line)

    def join(self) -> None:
        for t in self._threads:
            t.join(timeout=10)

    def error(self, code: int) -> str:
        for line in reversed(self.stderr):
            if line.startswith(_ERROR_PREFIX):
                return line[len(_ERROR_PREFIX) :]
        return f"jetsolve project stopped with exit status {code}"


def _kill_group(proc: subprocess.Popen) -> None:
    """Kill what is left of the child's process group (its cluster's worker processes)."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)


def _stop(proc: subprocess.Popen) -> None:
    """Interrupt the run as Ctrl-C would (it stops its cluster), then kill what remains."""
    with contextlib.suppress(ProcessLookupError):
        proc.send_signal(signal.SIGINT)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=STOP_GRACE_SECONDS)
    _kill_group(proc)
    proc.wait()


def _report(job: SequencePlan, out: _Output, code: int, started_ns: int) -> dict:
    path = job.output / REPORT_NAME
    summary = {"folder": job.label, "output": job.output_label, "ratio": job.ratio}
    said = "\n".join(line for line in out.stdout if line)
    if said.startswith("nothing to do"):
        count = len(job.frames)
        return {**summary, "frames": count, "written": 0, "skipped": count, "failed": 0}
    fresh = path.exists() and path.stat().st_mtime_ns >= started_ns
    if not fresh:
        raise ExpectedJobError(out.error(code))
    report = json.loads(path.read_text())
    for frame in report.get("results", []):
        for key in ("input", "output"):
            frame[key] = Path(frame[key]).name
    return {**report, **summary, "summary": said}


def run(job: SequencePlan, settings: Settings, ctx: JobContext) -> JobResult:
    """The job: the command in its own process group, its progress, cancel, the report."""
    job.output.mkdir(parents=True, exist_ok=True)
    started_ns = time.time_ns()
    proc = subprocess.Popen(
        command(job, settings),
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    out = _Output(proc, ctx.progress)
    try:
        while True:
            try:
                code = proc.wait(timeout=_POLL_SECONDS)
                break
            except subprocess.TimeoutExpired:
                if ctx.should_stop():
                    _stop(proc)
                    raise Cancelled("sequence projection cancelled") from None
    finally:
        if proc.poll() is None:  # an error of ours while it runs: it does not outlive the job
            _stop(proc)
        out.join()
    report = _report(job, out, code, started_ns)
    result = ctx.workdir / REPORT_NAME
    result.write_text(json.dumps(report, indent=1))
    return JobResult(result, REPORT_NAME, "application/json", report)


def start(jobs: JobManager, settings: Settings, job: SequencePlan) -> JobSnapshot:
    return jobs.submit("sequence-projection", lambda ctx: run(job, settings, ctx))
