"""Resume bookkeeping and chain planning, without a cluster."""

from pathlib import Path

import pytest

from jetsolve.cluster.engine import FrameJob, FrameOutcome, plan_chains, run_frame
from jetsolve.cluster.manifest import (
    file_sha256,
    options_sha256,
    remove_stale_temporaries,
    up_to_date,
    write_atomically,
)
from jetsolve.cluster.project_frames import ProjectFrames

from .frames import moving_frames


def _jobs(count):
    return [FrameJob(k, Path(f"in/{k}.npz"), Path(f"out/{k}.jetz")) for k in range(count)]


def test_chains_split_the_pending_frames_evenly_over_the_workers():
    chains, length = plan_chains(_jobs(24), {}, workers=2)
    assert length == 12 and [len(c.jobs) for c in chains] == [12, 12]
    chains, length = plan_chains(_jobs(100), {}, workers=2)
    assert length <= 16 and len(chains) % 2 == 0 and sum(len(c.jobs) for c in chains) == 100
    chains, _ = plan_chains(_jobs(5), {}, workers=2, chain_length=1)
    assert [c.jobs[0].index for c in chains] == [0, 1, 2, 3, 4]


def test_a_chain_after_an_up_to_date_frame_starts_from_it():
    done = {k: FrameOutcome(k, f"{k}.npz", f"out/{k}.jetz", "skipped") for k in (0, 1, 2, 5)}
    chains, _ = plan_chains(_jobs(8), done, workers=1)
    assert [[j.index for j in c.jobs] for c in chains] == [[3, 4], [6, 7]]
    assert chains[0].previous is done[2] and chains[1].previous is done[5]
    with pytest.raises(ValueError, match="--chain must be >= 1"):
        plan_chains(_jobs(3), {}, workers=1, chain_length=0)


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
