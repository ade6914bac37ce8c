"""The process-wide job manager as a FastAPI dependency (tests override ``get_job_manager``)."""

import atexit
import os
import tempfile
from functools import lru_cache
from pathlib import Path
from typing import Annotated

from fastapi import Depends

from app.jobs.manager import JobManager

ROOT_ENV = "JETFIELD_JOBS_DIR"
MAX_JOBS_ENV = "JETFIELD_JOBS_MAX"
DEFAULT_MAX_JOBS = 16


@lru_cache(maxsize=1)
def get_job_manager() -> JobManager:
    """Created on first use: files under ``$JETFIELD_JOBS_DIR`` or a per-process temp folder.

    The folder is removed when the process exits.
    """
    root = os.environ.get(ROOT_ENV) or str(
        Path(tempfile.gettempdir()) / f"jetfield-jobs-{os.getpid()}"
    )
    max_jobs = int(os.environ.get(MAX_JOBS_ENV) or DEFAULT_MAX_JOBS)
    manager = JobManager(Path(root), max_jobs=max_jobs, workers=1)
    atexit.register(manager.shutdown)
    return manager


JobManagerDep = Annotated[JobManager, Depends(get_job_manager)]
