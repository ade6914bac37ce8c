"""Background jobs (long exports, later long fits): manager and dependency."""

from app.jobs.deps import JobManagerDep, get_job_manager
from app.jobs.manager import (
    ExpectedJobError,
    JobContext,
    JobManager,
    JobNotFound,
    JobResult,
    JobsFull,
    JobSnapshot,
    snapshot_dict,
)

__all__ = [
    "ExpectedJobError",
    "JobContext",
    "JobManager",
    "JobManagerDep",
    "JobNotFound",
    "JobResult",
    "JobSnapshot",
    "JobsFull",
    "get_job_manager",
    "snapshot_dict",
]
