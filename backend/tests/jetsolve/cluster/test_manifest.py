"""Resume bookkeeping, without a cluster."""

import pytest

from jetsolve.cluster.engine import FrameJob, run_frame
from jetsolve.cluster.manifest import (
    file_sha256,
    options_sha256,
    remove_stale_temporaries,
    up_to_date,
    write_atomically,
)
from jetsolve.cluster.project_frames import ProjectFrames

from .frames import moving_frames


def test_an_output_is_up_to_date_only_with_its_input_options_and_bytes(tmp_path):
    source = moving_frames(tmp_path / "in", 1)[0]
    out = tmp_path / "out"
    out.mkdir()
    task = ProjectFrames({"particles": 16, "sigma": 3.0})
    job = FrameJob(0, source, out / "frame_000.jetz")
    options = options_sha256(task.kind, task.fingerprint())
    outcome = run_frame(task, job, options, None)
    assert outcome.status == "written" and outcome.metrics["particles"] == 16
    digest = file_sha256(source)
    assert up_to_date(job.output, "project", digest, options) is not None
    other = ProjectFrames({"particles": 16, "sigma": 2.0})
    assert (
        up_to_date(job.output, "project", digest, options_sha256("project", other.fingerprint()))
        is None
    )
    assert up_to_date(job.output, "project", "0" * 64, options) is None
    assert run_frame(task, job, options, None).status == "skipped"
    job.output.write_bytes(job.output.read_bytes()[:-1] + b"x")  # an edited output is redone
    assert up_to_date(job.output, "project", digest, options) is None
    assert run_frame(task, job, options, None).status == "written"


def test_a_failed_write_leaves_the_previous_file_and_no_temporary(tmp_path):
    target = tmp_path / "a.jetz"
    target.write_bytes(b"old")

    def fail(tmp):
        tmp.write_bytes(b"half")
        raise RuntimeError("killed")

    with pytest.raises(RuntimeError):
        write_atomically(target, fail)
    assert target.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["a.jetz"]
    stale = tmp_path / ".a.jetz.part-123.jetz"
    stale.write_bytes(b"left by a killed worker")
    (tmp_path / ".other.part-1").write_bytes(b"not ours")
    assert remove_stale_temporaries(tmp_path, [target]) == 1 and not stale.exists()


def test_what_a_projection_task_refuses():
    with pytest.raises(ValueError, match="drop --particles"):
        ProjectFrames({"particles": 10}, ratio=10.0)
    with pytest.raises(ValueError, match="drop --layout"):
        ProjectFrames({"layout": "poisson"}, ratio=10.0)
    with pytest.raises(ValueError, match="--ratio must be > 1"):
        ProjectFrames({}, ratio=0.5)
    with pytest.raises(ValueError, match="layout must be one of"):
        ProjectFrames({"layout": "spiral"})
    with pytest.raises(ValueError, match="precision must be one of"):
        ProjectFrames({}, precision="float8")
