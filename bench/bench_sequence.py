"""Benchmark of ``jetsolve.cluster``: a smoke-plume frame sequence projected on a LocalCluster.

Input: 24 consecutive frames (steps 27-50) of the 3D 64^3 PhiFlow smoke plume of ``plume.py``
(the last one is bench_projection.py's 3D field), cached as NPZ frames in
``~/.cache/jetfield-bench/`` and simulated when missing; without PhiFlow a synthetic moving
field is used instead, and the output says so. Each frame is projected at 10:1 (the .jetz file
against the raw float32 samples; 0-jets: a lane's first frame is a ratio fit choosing the
lattice and sigma, the frames after it keep them and start from the frame before) into
``.jetz`` files by ``jetsolve.cluster.engine.run_frames``, the engine of
``jetsolve project FRAME... --ratio 10 -o OUTDIR``.

Runs, each into a fresh folder: 1 worker (one kernel thread), 2 workers (one each: the
default here), the resumed rerun of the 2-worker run, and 2 workers with every frame started
from scratch (``chain_length=1``: no warm start) over the first ``--cold-frames`` frames. Per
run: wall time (cluster start included), frames per minute, mean per-frame seconds and solver
iterations, warm or cold, and before and after it how well the machine ran two processes at
once just then (``scaling_probe.py``: no two-worker run can beat that); then the speed-up,
what the warm start saves, the bytes a frame moves, and an estimate for N workers from those
measurements.

    .venv/bin/python bench/bench_sequence.py [--quick] [--frames 24] [--ratio 10]
        [--with-threads] [--skip-cold] [--cold-frames 6] [--keep DIR]
"""

from __future__ import annotations

# common first: it applies --blas-threads before numpy is loaded.
from common import load_line, machine_header, markdown_table  # isort: skip

import argparse
import os
import pickle
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from plume import BUOYANCY, INFLOW_RATE, _index_overflow_workaround, cache_dir
from scaling_probe import scaling_line

from jetsolve.cluster.connection import open_client
from jetsolve.cluster.engine import FrameJob, run_frames
from jetsolve.cluster.lanes import MAX_LANE, plan_lanes
from jetsolve.cluster.project_frames import ProjectFrames
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.npz import write_npz

#: The 64^3 plume's frames: steps FIRST_STEP .. FIRST_STEP + frames - 1 (dt 1 between frames).
FIRST_STEP = 27
RES, QUICK_RES = 64, 16
GIGABIT = 117e6  # bytes/s a 1 Gb/s link carries


def _save(path: Path, velocity: np.ndarray, res: int) -> None:
    box = (np.zeros(3), np.full(3, float(res)))
    write_npz(path, ExportGrid(velocity, *box))


def simulate_sequence(folder: Path, res: int, first: int, count: int, log) -> str:
    """The PhiFlow plume of plume.py, saving every step from ``first`` on as a frame.

    The same set-up and step as ``plume.simulate`` (which keeps only the last step).
    """
    from phi.flow import (
        Box,
        CenteredGrid,
        Solve,
        Sphere,
        StaggeredGrid,
        advect,
        extrapolation,
        fluid,
        resample,
        vec,
    )

    _index_overflow_workaround()
    names = "xyz"
    cells = {a: res for a in names}
    bounds = Box(**cells)
    velocity = StaggeredGrid(0, extrapolation.ZERO, bounds=bounds, **cells)
    smoke = CenteredGrid(0, extrapolation.BOUNDARY, bounds=bounds, **cells)
    centre = {a: res / 2 for a in names}
    centre["y"] = res * 0.12
    inflow = INFLOW_RATE * resample(
        Sphere(center=vec(**centre), radius=res * 0.08), to=smoke, soft=True
    )
    up = vec(**{a: (BUOYANCY if a == "y" else 0.0) for a in names})
    pressure = None
    started = time.perf_counter()
    for step in range(1, first + count):
        smoke = advect.mac_cormack(smoke, velocity, 1) + inflow
        velocity = advect.semi_lagrangian(velocity, velocity, 1) + resample(smoke * up, to=velocity)
        velocity, pressure = fluid.make_incompressible(
            velocity,
            (),
            Solve("CG", 1e-4, 1e-4, x0=pressure, max_iterations=5000, rank_deficiency=0),
        )
        if step >= first:
            v = velocity.at_centers().values.numpy("x,y,z,vector").astype(np.float32)
            _save(folder / f"plume_{step:04d}.npz", v, res)
        elapsed = time.perf_counter() - started
        log(f"  step {step}/{first + count - 1}, {elapsed:.0f} s")
    return (
        f"PhiFlow smoke plume, {res}^3 cells, steps {first}-{first + count - 1} "
        f"(dt 1, inflow {INFLOW_RATE}, buoyancy {BUOYANCY})"
    )


def synthetic_sequence(folder: Path, res: int, count: int) -> str:
    """Jets rising and turning: a smooth field that moves a little from frame to frame."""
    rng = np.random.default_rng(0)
    n = 40
    q0 = rng.uniform(0.2 * res, 0.8 * res, (n, 3))
    p = rng.normal(size=(n, 3))
    grid = GridSpec((res,) * 3, np.zeros(3), np.full(3, float(res)))
    for k in range(count):
        q = q0 + np.array([0.0, 0.3 * k, 0.0])
        field = JetField(q, p, None, 0.12 * res)
        _save(
            folder / f"synthetic_{k:04d}.npz", sample_velocity(field, grid, dtype=np.float32), res
        )
    return f"SYNTHETIC moving field (PhiFlow unavailable), {n} jets on {res}^3"


def input_frames(res: int, count: int, quick: bool, log) -> tuple[list[Path], str]:
    if quick:
        folder = Path(tempfile.mkdtemp(prefix="jetfield-seq-quick-"))
        return _sorted(folder, synthetic_sequence(folder, res, count))
    name = f"plume-3d-{res}-seq-steps{FIRST_STEP}-{FIRST_STEP + count - 1}-phiflow3.4"
    folder = cache_dir() / name
    described = folder / "description.txt"
    if described.exists():
        return _sorted(folder, described.read_text())
    partial = folder.with_name(folder.name + ".partial")
    partial.mkdir(parents=True, exist_ok=True)
    try:
        import phi  # noqa: F401

        log(f"{name}: not cached; simulating (PhiFlow, {FIRST_STEP + count - 1} steps)")
        text = simulate_sequence(partial, res, FIRST_STEP, count, log)
    except ImportError:
        log("PhiFlow is not installed (bash scripts/bench-setup.sh): using a synthetic field")
        folder = folder.with_name(f"synthetic-3d-{res}-seq-{count}")
        text = synthetic_sequence(partial, res, count)
    (partial / "description.txt").write_text(text)
    partial.replace(folder)
    return _sorted(folder, text)


def _sorted(folder: Path, text: str) -> tuple[list[Path], str]:
    return sorted(folder.glob("*.npz")), text


def cluster_start_seconds(workers: int, threads: int) -> float:
    started = time.perf_counter()
    with open_client(None, workers, kernel_threads=threads) as connection:
        connection.client.run(lambda: None)  # every worker up and answering
    return time.perf_counter() - started


def measured_run(label, task, frames, out, log, **options) -> dict:
    log(f"  {label}: {load_line()}")
    log(f"  {label}, before: {scaling_line()}")
    started = time.perf_counter()

    def progress(done: int, total: int) -> None:
        log(f"    {label}: {done}/{total} frames at {time.perf_counter() - started:.0f} s")

    report = run_frames(task, frames, out, progress=progress, **options)
    wall = time.perf_counter() - started
    results = report.frames
    fitted = [f for f in results if f.status == "written"]
    warm = [f for f in fitted if f.started_from]
    cold = [f for f in fitted if not f.started_from]
    row = {
        "label": label,
        "wall": wall,
        "report": report,
        "load": os.getloadavg()[0],
        "written": len(fitted),
        "skipped": report.count("skipped"),
        "failed": report.count("failed"),
        "warm": warm,
        "cold": cold,
    }
    log(
        f"  {label}: {wall:.1f} s, {len(fitted)} written, {row['skipped']} skipped, "
        f"{row['failed']} failed; {load_line()}"
    )
    log(f"  {label}, after: {scaling_line()}")
    return row


def _mean(values) -> float | None:
    values = list(values)
    return statistics.fmean(values) if values else None


def _fmt(x, spec=".1f", unit="") -> str:
    return "-" if x is None else f"{x:{spec}}{unit}"


def _frame_stats(frames) -> tuple:
    return (
        _mean(f.seconds for f in frames),
        _mean(f.metrics["iterations"] for f in frames),
        _mean(f.metrics["fitSeconds"] for f in frames),
    )


def run_table(rows) -> str:
    table = []
    for row in rows:
        warm_s, warm_it, _ = _frame_stats(row["warm"])
        cold_s, cold_it, _ = _frame_stats(row["cold"])
        per_minute = 60 * row["written"] / row["wall"] if row["written"] else None
        table.append(
            [
                row["label"],
                f"{row['wall']:.1f} s",
                _fmt(per_minute, ".2f"),
                f"{row['written']} / {row['skipped']} / {row['failed']}",
                f"{len(row['warm'])}: {_fmt(warm_s, '.1f', ' s')}, {_fmt(warm_it, '.0f')} it.",
                f"{len(row['cold'])}: {_fmt(cold_s, '.1f', ' s')}, {_fmt(cold_it, '.0f')} it.",
                f"{row['load']:.1f}",
            ]
        )
    headers = [
        "run",
        "wall (cluster start included)",
        "frames / min",
        "written / skipped / failed",
        "warm frames: mean s, iterations",
        "cold frames: mean s, iterations",
        "load (1 min) after",
    ]
    return markdown_table(headers, table)


def quality_line(row) -> str:
    fitted = [f.metrics for f in row["report"].frames if f.status == "written"]
    return (
        f"{row['label']}: relative L2 mean {_mean(m['relativeL2'] for m in fitted):.4f} "
        f"(baseline {_mean(m['baselineRelativeL2'] for m in fitted):.4f}), "
        f"{fitted[0]['particles']} particles (order {fitted[0]['order']}), .jetz file "
        f"{_mean(m['compressionRatio'] for m in fitted):.2f}:1 on average, "
        f"sigma {statistics.fmean(m['sigma'] for m in fitted):.3f}"
    )


def bytes_per_frame(task, frames, row) -> dict:
    written = [f for f in row["report"].frames if f.status == "written"]
    out_bytes = _mean(f.bytes for f in written)
    sidecars = _mean(Path(f.output + ".json").stat().st_size for f in written)
    message = len(pickle.dumps(task)) + len(pickle.dumps(written[0]))
    return {
        "input": _mean(p.stat().st_size for p in frames),
        "output": out_bytes + sidecars,
        "scheduler": message,
    }


def estimate(t_warm, t_cold, t_start, moved, frames_counts, workers_counts) -> str:
    """Minutes for f frames on n workers: the planner's lanes (one cold frame each), the
    frames shared evenly (the lanes of a span meet where the costs put them), a lane's cold
    frame the least a worker waits for."""
    rows, base = [], {}
    per_frame = moved["input"] + moved["output"] + moved["scheduler"]
    for n in workers_counts:
        cells = [str(n)]
        for f in frames_counts:
            jobs = [FrameJob(k, Path(f"{k}"), Path(f"{k}.jetz")) for k in range(f)]
            colds = len(plan_lanes(jobs, {}, n)[0])
            work = f * t_warm + colds * (t_cold - t_warm)
            seconds = t_start + max(t_cold, work / n)
            if n == workers_counts[0]:
                base[f] = seconds
            cells.append(f"{seconds / 60:.1f} min ({base[f] / seconds:.1f}x)")
        rate = n * per_frame / t_warm
        cells.append(f"{rate / 1e6:.2f} MB/s ({100 * rate / GIGABIT:.2f} % of 1 Gb/s)")
        rows.append(cells)
    headers = ["workers"] + [f"{f} frames (speed-up)" for f in frames_counts]
    return markdown_table(headers + ["storage traffic"], rows)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="6 synthetic 16^3 frames: the script runs")
    p.add_argument("--frames", type=int, default=24)
    p.add_argument("--ratio", type=float, default=10.0)
    p.add_argument("--with-threads", action="store_true", help="also 1 worker with 2 threads")
    p.add_argument("--skip-cold", action="store_true", help="leave out the no-warm-start run")
    p.add_argument(
        "--cold-frames",
        type=int,
        default=6,
        help="frames of the no-warm-start run (the first ones; default 6)",
    )
    p.add_argument("--keep", metavar="DIR", help="write the outputs under DIR (kept)")
    p.add_argument("--prepare", action="store_true", help="only simulate (cache) the input")
    args = p.parse_args()
    log = lambda text: print(text, file=sys.stderr, flush=True)  # noqa: E731
    res, count = (QUICK_RES, 6) if args.quick else (RES, args.frames)
    print("# Frame sequences on a LocalCluster (`bench/bench_sequence.py`)\n")
    print(machine_header())
    frames, description = input_frames(res, count, args.quick, log)
    print(f"- input: {len(frames)} frames, {description}")
    if args.prepare:
        return
    task = ProjectFrames({}, ratio=args.ratio, orders=(0,))
    print(f"- task: ProjectFrames, ratio {args.ratio:g}, options {task.fingerprint()}")
    cores = os.cpu_count() or 1
    start_1, start_2 = cluster_start_seconds(1, 1), cluster_start_seconds(2, 1)
    print(f"- LocalCluster start and stop: 1 worker {start_1:.1f} s, 2 workers {start_2:.1f} s")
    root = Path(args.keep or tempfile.mkdtemp(prefix="jetfield-seq-"))
    rows = []
    one = measured_run(
        "1 worker, 1 thread", task, frames, root / "w1", log, workers=1, kernel_threads=1
    )
    rows.append(one)
    two = measured_run(
        "2 workers, 1 thread each", task, frames, root / "w2", log, workers=2, kernel_threads=1
    )
    rows.append(two)
    rows.append(
        measured_run(
            "rerun of the 2-worker run", task, frames, root / "w2", log, workers=2, kernel_threads=1
        )
    )
    if args.with_threads:
        rows.append(
            measured_run(
                f"1 worker, {cores} threads",
                task,
                frames,
                root / "w1t",
                log,
                workers=1,
                kernel_threads=cores,
            )
        )
    cold = None
    if not args.skip_cold:
        cold_count = min(len(frames), args.cold_frames)
        cold = measured_run(
            f"2 workers, no warm start (chain 1), first {cold_count} frames",
            task,
            frames[:cold_count],
            root / "cold",
            log,
            workers=2,
            kernel_threads=1,
            chain_length=1,
        )
        rows.append(cold)
    print(f"\n- end: {load_line()}\n")
    print(run_table(rows))
    print()
    for row in (one, two, cold):
        if row is not None:
            print(f"- {quality_line(row)}")
    print(
        f"- speed-up, 2 workers against 1: {one['wall'] / two['wall']:.2f}x wall; "
        f"{(one['wall'] - start_1) / (two['wall'] - start_2):.2f}x without the cluster's start"
    )
    print(f"- resumed rerun: {rows[2]['wall']:.2f} s for {rows[2]['skipped']} skipped frames")
    warm_s, warm_it, warm_fit = _frame_stats(two["warm"])
    cold_pool = cold["cold"] if cold is not None else two["cold"]
    cold_s, cold_it, cold_fit = _frame_stats(cold_pool)
    print(
        f"- warm start: {warm_it:.1f} iterations and {warm_s:.1f} s a frame (fit "
        f"{warm_fit:.1f} s) against {cold_it:.1f} and {cold_s:.1f} s (fit {cold_fit:.1f} s) "
        f"from scratch ({len(cold_pool)} cold frames)"
    )
    if cold is not None:
        cold_frames = cold["written"] + cold["skipped"] + cold["failed"]
        per_frame = (cold["wall"] - start_2) / cold_frames * len(frames)
        print(
            f"- whole sequence on 2 workers: {two['wall']:.1f} s warm-started; from scratch "
            f"{cold['wall']:.1f} s for {cold_frames} frames, about {per_frame + start_2:.0f} s "
            f"for {len(frames)} at that rate ({(per_frame + start_2) / two['wall']:.2f}x)"
        )
    moved = bytes_per_frame(task, frames, two)
    print(
        f"- bytes a frame moves: input {moved['input'] / 1e6:.2f} MB read, output + sidecar "
        f"{moved['output'] / 1e3:.1f} kB written, scheduler messages ~{moved['scheduler']} B"
    )
    print(
        "\nEstimate for N workers (one core each; per-frame seconds of the 2-worker runs, "
        f"{start_2:.1f} s to start a cluster, lanes of {MAX_LANE} frames at most on average; "
        "storage traffic at the warm rate):\n"
    )
    print(estimate(warm_s, cold_s, start_2, moved, (24, 240), (1, 2, 4, 8, 16, 32, 64)))


if __name__ == "__main__":
    main()
