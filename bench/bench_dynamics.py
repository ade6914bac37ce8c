"""Benchmark of the jet-particle dynamics and of a field sequence exported frame by frame.

Case: 100 3D 1-jets (a 5 x 5 x 4 lattice at a spacing of 1.2 sigma, sigma 1, seed 0, momenta
and trace-free mu standard normal times 0.2), run by ``jetsolve.dynamics.simulate.simulate``:
RK4 steps of dt = 1/240, every step kept, the energy of every frame and the close-in checks
included (the whole call the CLI and the server make). The compiled sums and the numpy
reference run in the same process, in turns; steps per second is steps / wall time of one call,
steps per CPU second divides by the process's CPU time instead (what the other work of a shared
machine does not change). Goal: 60 steps/s.

Then the 120-frame sequence: the run's trajectory (120 steps at 24 fps) as a linear timeline,
each frame sampled on a 64^3 grid around the particles and written as VDB by
``jetsolve.export.sequence.export_sequence`` (``out_0001.vdb`` ... ``out_0120.vdb``). Goal:
under 60 s. Last, where one frame's time goes: sampling, and the whole export to NPZ and VDB.

    .venv/bin/python bench/bench_dynamics.py [--quick]
"""

from __future__ import annotations

# common first: it applies --blas-threads before numpy is loaded.
from common import fmt_time, load_line, machine_header, markdown_table, parser  # isort: skip

import tempfile
import time
from pathlib import Path

import numpy as np

from jetsolve.dynamics.hamiltonian import JetState
from jetsolve.dynamics.simulate import simulate
from jetsolve.export.fields import export_field
from jetsolve.export.sequence import export_sequence
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.formats.vdb import vdb_status
from jetsolve.timeline.keyframes import Keyframe, Timeline

SIGMA = 1.0
SPACING = 1.2
FPS = 24.0
#: Time step of the steps/s runs: small enough that the energy drift stays small.
DT = 1.0 / 240.0
GOAL_STEPS_PER_SECOND = 60.0
GOAL_SEQUENCE_SECONDS = 60.0


def lattice_state(shape=(5, 5, 4), seed: int = 0) -> JetState:
    axes = [np.arange(k) * SPACING * SIGMA for k in shape]
    q = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    rng = np.random.default_rng(seed)
    mu = rng.standard_normal((q.shape[0], 3, 3))
    mu -= np.trace(mu, axis1=1, axis2=2)[:, None, None] / 3 * np.eye(3)
    return JetState(q, 0.2 * rng.standard_normal(q.shape), 0.2 * mu, SIGMA)


def time_run(state, steps, backend, duration):
    """Wall and CPU seconds of one run (CPU: this process, all its threads)."""
    t0, c0 = time.perf_counter(), time.process_time()
    run = simulate(state, duration, steps, backend=backend)
    return time.perf_counter() - t0, time.process_time() - c0, run


def main(argv=None) -> None:
    args = parser(__doc__.splitlines()[0]).parse_args(argv)
    state = lattice_state()
    fast_steps, ref_steps = (20, 1) if args.quick else (240, 4)
    frames, res = (range(1, 9), 16) if args.quick else (range(1, 121), 64)
    print("## Dynamics benchmark" + (" (--quick)" if args.quick else ""))
    print()
    print(machine_header())
    print()
    t0 = time.perf_counter()
    simulate(state, 0.01, 1)  # compile / load the cached sums outside the timings
    print(f"- compiled sums loaded/compiled before timing: {fmt_time(time.perf_counter() - t0)}")
    rows = []
    for backend, steps in (("numba", fast_steps), ("numpy", ref_steps)) * 2:
        seconds, cpu, run = time_run(state, steps, backend, steps * DT)
        rows.append([
            backend, f"{state.n} 3D 1-jets", str(steps), fmt_time(seconds),
            f"{steps / seconds:.1f}", f"{steps / cpu:.1f}", f"{run.energy_drift:.1e}",
            load_line().split(";")[0],
        ])  # fmt: skip
    print()
    print(markdown_table(
        ["sums", "particles", "RK4 steps", "wall", "steps/s", "steps per CPU s", "energy drift",
         "load"], rows
    ))  # fmt: skip
    fast = [float(r[4]) for r in rows if r[0] == "numba"]
    ref = [float(r[4]) for r in rows if r[0] == "numpy"]
    print()
    print(
        f"- compiled: {min(fast):.1f} to {max(fast):.1f} steps/s (goal {GOAL_STEPS_PER_SECOND:g}); "
        f"{min(fast) / max(ref):.0f} to {max(fast) / min(ref):.0f} times the numpy reference"
    )

    vdb = vdb_status()
    if not vdb.available:
        print(f"- sequence: skipped, VDB unavailable ({vdb.reason})")
        return
    _, _, run = time_run(state, len(frames), "numba", len(frames) / FPS)
    ids = tuple(f"p{i}" for i in range(state.n))
    sigma = np.full(state.n, SIGMA)
    keys = [Keyframe(float(t), ids, run.q[k], run.p[k], run.mu[k], sigma) for k, t in
            enumerate(run.t)]  # fmt: skip
    timeline = Timeline(keys, "linear")
    lo = run.q.min(axis=(0, 1)) - 2 * SIGMA
    hi = run.q.max(axis=(0, 1)) + 2 * SIGMA
    grid = GridSpec((res,) * 3, lo.tolist(), hi.tolist())
    with tempfile.TemporaryDirectory(prefix="bench-dynamics-") as tmp:
        t0 = time.perf_counter()
        report = export_sequence(
            timeline, grid, str(Path(tmp) / "out_####.vdb"), frames, FPS, preset="houdini"
        )
        seconds = time.perf_counter() - t0
        size = sum(Path(f).stat().st_size for f in report.files)
    print()
    print(markdown_table(
        ["sequence", "grid", "frames", "wall", "per frame", "bytes", "load"],
        [[
            "export_sequence -> VDB", f"{res}^3", str(report.frames), fmt_time(seconds),
            fmt_time(seconds / report.frames), f"{size / 1e6:.1f} MB", load_line().split(";")[0],
        ]],
    ))  # fmt: skip
    print()
    print(f"- sequence goal: under {GOAL_SEQUENCE_SECONDS:g} s; {load_line()}")
    print()
    print(
        markdown_table(["one frame's part (mean of 5 frames)", "wall"], frame_parts(timeline, grid))
    )


def frame_parts(timeline, grid) -> list:
    """Where a frame's time goes: sampling alone, the whole export to NPZ (no OpenVDB worker)
    and to VDB (one worker interpreter a file)."""
    times = [timeline.start + k / FPS for k in range(5)]
    fields = [timeline.field_at(t) for t in times]
    rows = []
    t0 = time.perf_counter()
    for field in fields:
        sample_velocity(field, grid)
    rows.append(["sample_velocity", fmt_time((time.perf_counter() - t0) / 5)])
    with tempfile.TemporaryDirectory(prefix="bench-dynamics-") as tmp:
        for fmt in ("npz", "vdb"):
            t0 = time.perf_counter()
            for k, field in enumerate(fields):
                export_field(field, grid, Path(tmp) / f"f{k}.{fmt}", preset="houdini")
            rows.append([f"export_field -> {fmt}", fmt_time((time.perf_counter() - t0) / 5)])
    return rows


if __name__ == "__main__":
    main()
