"""Background jobs (big exports, projections): worker threads, progress, cancel, files."""

from app.jobs.manager import (
    ClientJobsFull,
    ExpectedJobError,
    JobContext,
    JobHasNoFile,
    JobManager,
    JobNotFound,
    JobResult,
    JobsFull,
    JobSnapshot,
    snapshot_dict,
)

__all__ = [
    "ClientJobsFull",
    "ExpectedJobError",
    "JobContext",
    "JobHasNoFile",
    "JobManager",
    "JobNotFound",
    "JobResult",
    "JobSnapshot",
    "JobsFull",
    "snapshot_dict",
]
