"""Frame sequences through ``jetsolve.cluster``: ``project`` and ``deform`` over several
inputs, ``sample --frames`` on a cluster.

``project FRAME... -o OUTDIR`` writes ``OUTDIR/<stem>.jetz`` per frame, ``deform SCENE
FRAME... -o OUTDIR`` each moved frame under its own name, and both ``OUTDIR/report.json``,
through ``jetsolve.cluster``: on a LocalCluster of this machine's cores,
or on the Dask cluster at ``--scheduler ADDRESS``. A rerun skips the frames that are up to date.
The commands dispatch here when ``wants_sequence`` says so; ``add_cluster_arguments`` adds the
options. ``sample SCENE --frames A-B -o out_####.vdb`` comes here (``run_sample_frames``) when
``--scheduler`` or ``--workers`` is given: its frames go to the pattern's folder with their
sidecars, the report to ``out_report.json`` beside them. Progress is one bar with frames done
and the ETA on a terminal, otherwise one line per frame on stderr, ``projecting 3/24 frames,
ETA 40 s`` (what the server's sequence job reads).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from jetsolve.cli.common import CliError, ProgressBar, write_atomically
from jetsolve.cluster.connection import CONNECT_TIMEOUT, ClusterUnavailable
from jetsolve.formats.frame_files import FRAME_FORMATS

__all__ = [
    "add_cluster_arguments",
    "add_sequence_commands",
    "projection_task",
    "run_deform_frames",
    "run_project_frames",
    "run_sample_frames",
    "wants_sequence",
]

#: What runs the frames without ``--scheduler``, as the option's help says it.
_LOCAL_DEFAULT = "a local cluster of this machine's cores, started for the run"


def _positive(kind):
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
        if not value > 0:
            raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
        return value

    return parse


def add_cluster_arguments(
    p: argparse.ArgumentParser, *, chain: bool = True, default: str = _LOCAL_DEFAULT
) -> None:
    """``--scheduler``, ``--workers``, ``--chain`` (unless ``chain`` is False: frames that do
    not start from each other) and ``--connect-timeout``; ``default`` says what runs the
    frames without ``--scheduler``."""
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler (e.g. tcp://10.0.0.5:8786) whose workers compute the "
        f"frames; default: {default}",
    )
    p.add_argument(
        "--workers",
        type=_positive(int),
        metavar="N",
        help="worker processes of the local cluster (default: one per core)",
    )
    if chain:
        p.add_argument(
            "--chain",
            type=_positive(int),
            metavar="N",
            help="fixed chains of N consecutive frames, each frame starting from the one before "
            "(default: spans of frames worked from both ends at once, the two meeting where "
            "the frames' costs put them, about 16 frames from each end; 1: every frame from "
            "scratch)",
        )
    p.add_argument(
        "--connect-timeout",
        type=_positive(float),
        default=CONNECT_TIMEOUT,
        metavar="S",
        help=f"seconds to wait for --scheduler to answer (default {CONNECT_TIMEOUT:g})",
    )


def add_sequence_commands(sub) -> None:
    """Nothing to register: ``project`` and ``deform`` take several inputs themselves and call
    ``run_project_frames`` / ``run_deform_frames`` (``wants_sequence``)."""


def _inputs(args, name: str) -> list:
    value = getattr(args, name)
    return [value] if isinstance(value, str | Path) else list(value)


def wants_sequence(args, name: str = "field") -> bool:
    """Several inputs, or ``-o`` a folder (existing, or written with a trailing slash)."""
    out = str(args.output)
    return len(_inputs(args, name)) > 1 or Path(out).is_dir() or out.endswith(("/", os.sep))


def _sigma(text) -> float | None:
    if text is None or text == "auto":
        return None
    try:
        value = float(text)
    except ValueError:
        raise CliError(f"--sigma must be a number or 'auto', got {text!r}") from None
    if not value > 0:
        raise CliError(f"--sigma must be > 0, got {text}")
    return value


def projection_task(args):
    """The per-frame projection of the ``project`` command's options."""
    from jetsolve.cluster.project_frames import ProjectFrames

    options = {
        "layout": getattr(args, "layout", "grid"),
        "spacing": getattr(args, "spacing", None),
        "particles": getattr(args, "particles", None),
        "sigma": _sigma(getattr(args, "sigma", "auto")),
        "ridge": getattr(args, "ridge", 1e-8),
        "seed": getattr(args, "seed", 0),
        "method": getattr(args, "method", "auto"),
    }
    order = getattr(args, "order", None)
    if order is not None:
        options["order"] = order
    if getattr(args, "max_iterations", None) is not None:
        options["maxiter"] = args.max_iterations
    try:
        return ProjectFrames(
            options=options,
            ratio=getattr(args, "ratio", None),
            spacing_voxels=getattr(args, "spacing_voxels", None),
            precision=getattr(args, "precision", "float32"),
            orders=(order,) if order is not None else (0, 1),
        )
    except ValueError as exc:
        raise CliError(str(exc)) from None


def _output_folder(args) -> Path:
    out = Path(args.output)
    if out.is_file() or (not out.exists() and out.suffix.lower() in (".json", ".jetz")):
        raise CliError(
            f"-o {args.output}: several frames are written to a folder (OUTDIR/<stem>.jetz and "
            "OUTDIR/report.json), not to one file"
        )
    return out


def _run(task, args, inputs: list, label: str, outdir: Path | None = None, **engine):
    """``run_frames`` with the command's cluster options and the progress of ``label``;
    ``engine``: more of ``run_frames``' options."""
    from jetsolve.cluster.engine import run_frames

    if not inputs:
        raise CliError("no input frames")
    bar = ProgressBar(label)

    def show(done: int, total: int) -> None:
        bar.label = f"{label} {done}/{total} frames"
        if bar.enabled:
            bar(done / total if total else 1.0)
        else:  # a log (or the server's job) gets a line per frame instead of the bar
            elapsed = time.monotonic() - bar.start
            eta = elapsed * (total - done) / done if done else None
            when = "ETA -" if eta is None else f"ETA {eta:.0f} s"
            print(f"{bar.label}, {when}", file=sys.stderr, flush=True)

    options = {
        "scheduler": getattr(args, "scheduler", None),
        "workers": getattr(args, "workers", None),
        "chain_length": getattr(args, "chain", None),
        "connect_timeout": getattr(args, "connect_timeout", CONNECT_TIMEOUT),
        "progress": show,
        **engine,
    }
    try:
        return run_frames(
            task, inputs, _output_folder(args) if outdir is None else outdir, **options
        )
    except ClusterUnavailable as exc:
        raise CliError(str(exc)) from None
    except KeyboardInterrupt:
        print(
            "jetsolve: the frames written so far are kept; rerun the same command to go on",
            file=sys.stderr,
        )
        raise


def _summary(report, out: Path, report_path: Path | None = None) -> None:
    written, skipped, failed = (report.count(s) for s in ("written", "skipped", "failed"))
    if not written and not failed:
        print(f"nothing to do: {skipped} frames up to date in {out} (skipped, nothing written)")
        return
    print(
        f"{written} frames written, {skipped} skipped (up to date), {failed} failed, on "
        f"{report.cluster}, {report.seconds:.1f} s; report: {report_path or out / 'report.json'}"
    )


def _fail_if_any(report, report_path: Path, describe=lambda frame: frame.input) -> None:
    """Each failed frame on stderr (``describe`` names it), then a CliError counting them."""
    failures = report.failures
    for frame in failures:
        print(f"jetsolve: frame {describe(frame)}: {frame.error}", file=sys.stderr)
    if failures:
        raise CliError(
            f"{len(failures)} of {len(report.frames)} frames failed (listed above and in "
            f"{report_path}); the others were written"
        )


def run_project_frames(args) -> None:
    """``jetsolve project FRAME... -o OUTDIR [--ratio R] [--scheduler ADDRESS] [--workers N]``."""
    if getattr(args, "warm_start", None) is not None:
        raise CliError(
            "--warm-start is for one frame: in a sequence every frame starts from the one before"
        )
    if getattr(args, "report", None):
        raise CliError("a sequence writes OUTDIR/report.json: leave out --report")
    task = projection_task(args)
    out = Path(args.output)
    report = _run(task, args, _inputs(args, "field"), "projecting")
    _summary(report, out)
    fitted = [f.metrics for f in report.frames if f.ok and f.metrics]
    if fitted:
        ours = sum(m["relativeL2"] for m in fitted) / len(fitted)
        base = sum(m["baselineRelativeL2"] for m in fitted) / len(fitted)
        warm = sum(1 for m in fitted if m.get("warmStart", {}).get("used"))
        print(
            f"relative L2 error: mean {ours:.3e} (downsampled baseline at equal storage "
            f"{base:.3e}); {warm} of {len(fitted)} frames started from the frame before"
        )
    _fail_if_any(report, out / "report.json")


def run_deform_frames(args) -> None:
    """``jetsolve deform SCENE FRAME... --time T -o OUTDIR``: every frame moved by the flow."""
    from jetsolve.cluster.deform_frames import DeformFrames

    if getattr(args, "report", None):
        raise CliError("a sequence writes OUTDIR/report.json: leave out --report")
    inputs = _inputs(args, "input")
    others = [i for i in inputs if Path(i).suffix.lower() not in FRAME_FORMATS]
    if others:
        raise CliError(
            f"{others[0]}: a sequence deforms frames ({', '.join(FRAME_FORMATS)}); "
            "move point sets one file at a time"
        )
    try:
        task = DeformFrames(
            args.scene,
            args.time,
            args.steps,
            getattr(args, "ridge", 0.0),
            method=getattr(args, "method", "grid"),
        )
    except ValueError as exc:
        raise CliError(str(exc)) from None
    out = Path(args.output)
    report = _run(task, args, inputs, "deforming")
    _summary(report, out)
    _fail_if_any(report, out / "report.json")


def run_sample_frames(args, moving, grid, frames: range, options: dict) -> None:
    """``jetsolve sample SCENE --frames A-B -o out_####.ext`` with ``--scheduler ADDRESS`` or
    ``--workers N``: frame k is ``moving`` at its time, sampled on ``grid`` with ``options``
    (``export_field``'s), one Dask task per frame (nothing to warm-start)."""
    from jetsolve.cluster.sample_frames import SampleFrames
    from jetsolve.export.sequence import SequenceReport, frame_paths, report_path_of

    paths = frame_paths(args.output, frames)
    try:
        task = SampleFrames(
            args.scene,
            args.output,
            frames[0],
            args.fps,
            grid.resolution,
            tuple(float(x) for x in grid.bounds_min),
            tuple(float(x) for x in grid.bounds_max),
            options,
            getattr(args, "ridge", 0.0),
        )
    except ValueError as exc:
        raise CliError(str(exc)) from None
    outdir, report_path = paths[0].parent, report_path_of(args.output)
    sources = [args.scene] * len(frames)
    report = _run(
        task,
        args,
        sources,
        "sampling",
        outdir,
        frames=list(frames),
        chain_length=1,
        report_name=report_path.name,
    )
    _summary(report, outdir, report_path)
    print(f"frames {paths[0]} .. {paths[-1]} at {args.fps:g} fps")
    _fail_if_any(
        report, report_path, lambda frame: f"{frames[frame.index]} ({Path(frame.output).name})"
    )
    if getattr(args, "report", None):
        times = [task.time_of(moving.timeline, frame) for frame in frames]
        summary = SequenceReport(len(paths), float(args.fps), times, [str(p) for p in paths])
        text = json.dumps(summary.to_dict(), indent=2) + "\n"
        write_atomically(Path(args.report), lambda fh: fh.write(text.encode()))
