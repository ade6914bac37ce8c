"""Benchmark of the live session (``/api/session``) over a real WebSocket on localhost.

Starts the app with uvicorn in a subprocess, connects with the ``websockets`` client and
measures, per edit, the time from sending a revision to its first binary batch and to its
``done``:

- 2D: 64 free 0-jets, 400 evenly spaced lines (density 90 gives the 400);
- 3D: 200 free 1-jets, 300 lines;
- 3D solved: 200 constrained 1-jets on a helix at spacing sigma (tangent velocity, a spin
  about the tangent), 300 lines: every edit re-solves the 2200-unknown system;

each edit moves one particle a little and waits for ``done`` before the next.  Then a
burst: edits at a fixed rate (default 60 per second for 10 s) without waiting, counting
the revisions the server dropped and the server's resident memory (RSS) before and after.

Then, in this process (no server), the same scenes phase by phase (median over
``--phase-runs`` edits): parsing, solve + report, the coarse pass, the grid build, the
full pass on the grid (the session's field), the full pass on the exact field (REST's), and
once the Python reference tracer on the exact field, with the ratio reference / compiled.
The first two scenes hold free particles only, so "solve" builds the field and solves nothing.

Usage::

    .venv/bin/python bench/bench_session.py                 # the full run (long: see --help)
    .venv/bin/python bench/bench_session.py --edits-2d 5 --edits-3d 2 --burst-seconds 2
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import statistics
import subprocess
import sys
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault(
    "OPENBLAS_NUM_THREADS", "1"
)  # as the server does (app/__main__.py), before numpy loads

import numpy as np  # noqa: E402
from common import edited  # noqa: E402
from steal import StealMeter  # noqa: E402
from websockets.asyncio.client import connect  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MAGIC = b"JFSB"


@dataclass(frozen=True)
class Case:
    name: str
    scene: dict
    settings: dict


@dataclass(frozen=True)
class EditTiming:
    first_batch_ms: float
    done_ms: float
    lines: int
    server_ms: float


def scene_2d(n: int = 64, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    particles = [
        {
            "position": rng.uniform(-2.5, 2.5, 2).tolist(),
            "sigma": 0.6,
            "order": 0,
            "momentum": rng.normal(size=2).tolist(),
        }
        for _ in range(n)
    ]
    return {
        "schemaVersion": 1,
        "dim": 2,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-3, -3], "max": [3, 3]},
        "particles": particles,
        "elements": [],
    }


def scene_3d(n: int = 200, seed: int = 1) -> dict:
    rng = np.random.default_rng(seed)
    particles = []
    for _ in range(n):
        mu = rng.normal(size=(3, 3))
        mu -= np.trace(mu) / 3 * np.eye(3)
        particles.append(
            {
                "position": rng.uniform(-2.5, 2.5, 3).tolist(),
                "sigma": 0.6,
                "order": 1,
                "momentum": rng.normal(size=3).tolist(),
                "mu": mu.tolist(),
            }
        )
    return {
        "schemaVersion": 1,
        "dim": 3,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-3, -3, -3], "max": [3, 3, 3]},
        "particles": particles,
        "elements": [],
    }


def scene_3d_solved(n: int = 200, turns: float = 4.0) -> dict:
    """n constrained 1-jets on a helix (radius 1.5, height 4), spacing = sigma.

    Each one's target is the unit tangent and a spin about it.
    """
    t = np.linspace(0.0, 2 * np.pi * turns, n)
    radius, rise = 1.5, 4.0 / (2 * np.pi * turns)
    pos = np.stack([radius * np.cos(t), radius * np.sin(t), rise * t - 2.0], axis=1)
    tangent = np.stack([-radius * np.sin(t), radius * np.cos(t), np.full_like(t, rise)], axis=1)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    sigma = float(np.median(np.linalg.norm(np.diff(pos, axis=0), axis=1)))
    particles = []
    for q, T in zip(pos, tangent):
        spin = np.array(
            [[0.0, -T[2], T[1]], [T[2], 0.0, -T[0]], [-T[1], T[0], 0.0]]
        )  # rotation about T
        particles.append(
            {
                "position": q.tolist(),
                "sigma": sigma,
                "order": 1,
                "targetVelocity": T.tolist(),
                "targetGradient": spin.tolist(),
            }
        )
    return {
        "schemaVersion": 1,
        "dim": 3,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-3, -3, -3], "max": [3, 3, 3]},
        "particles": particles,
        "elements": [],
    }


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for pid {pid}")


def start_server(port: int) -> subprocess.Popen:
    env = dict(os.environ, PORT=str(port), JETFIELD_LOG_LEVEL="warning")
    proc = subprocess.Popen([sys.executable, "-m", "app"], cwd=ROOT, env=env)
    url = f"http://127.0.0.1:{port}/api/health"
    deadline = time.monotonic() + 120  # a first start may compile the numba kernels
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=1) as r:
                if r.status == 200:
                    return proc
        except OSError:
            time.sleep(0.1)
    proc.terminate()
    raise RuntimeError("server did not start")


def revision_of_frame(frame: bytes) -> int:
    assert frame[:4] == MAGIC, "not a session batch"
    return int.from_bytes(frame[8:12], "little")


async def timed_edits(url: str, case: Case, edits: int, first_revision: int) -> list[EditTiming]:
    """Send ``edits`` revisions one after another, each after the previous one's done."""
    out = []
    async with connect(url, max_size=None) as ws:
        for k in range(edits):
            revision = first_revision + k
            message = json.dumps(
                {
                    "type": "scene",
                    "revision": revision,
                    "scene": edited(case.scene, k),
                    "settings": case.settings,
                }
            )
            t0 = time.perf_counter()
            await ws.send(message)
            first = None
            while True:
                frame = await ws.recv()
                now = time.perf_counter()
                if isinstance(frame, bytes):
                    if first is None and revision_of_frame(frame) == revision:
                        first = now
                    continue
                body = json.loads(frame)
                if body["revision"] != revision:
                    continue
                if body["type"] == "error":
                    raise RuntimeError(f"{case.name}: {body}")
                if body["type"] == "done":
                    out.append(
                        EditTiming(
                            1000 * ((first or now) - t0),
                            1000 * (now - t0),
                            body["lines"],
                            body["elapsedMs"],
                        )
                    )
                    break
    return out


async def burst(url: str, case: Case, rate: float, seconds: float, first_revision: int) -> dict:
    """Edits at ``rate`` per second for ``seconds`` without waiting; then wait for the last done."""
    count = int(rate * seconds)
    last = first_revision + count - 1
    dones: list[dict] = []
    async with connect(url, max_size=None) as ws:

        async def reader():
            while True:
                frame = await ws.recv()
                if isinstance(frame, bytes):
                    continue
                body = json.loads(frame)
                if body["type"] == "error":
                    raise RuntimeError(f"burst: {body}")
                if body["type"] == "done":
                    dones.append(body)
                    if body["revision"] == last:
                        return

        task = asyncio.create_task(reader())
        t0 = time.perf_counter()
        for k in range(count):
            delay = t0 + k / rate - time.perf_counter()
            if delay > 0:
                await asyncio.sleep(delay)
            await ws.send(
                json.dumps(
                    {
                        "type": "scene",
                        "revision": first_revision + k,
                        "scene": edited(case.scene, k),
                        "settings": case.settings,
                    }
                )
            )
        sent_s = time.perf_counter() - t0
        await task
        drained_s = time.perf_counter() - t0
    return {
        "sent": count,
        "sent_s": sent_s,
        "drained_s": drained_s,
        "done": len(dones),
        "dropped": dones[-1]["dropped"],
        "last_done": dones[-1]["revision"] == last,
    }


def phase_table(cases: list[Case], runs: int, reference_runs: int) -> None:
    """Median in-process time of each phase of a revision's work, and the reference tracer's.

    Each run moves one particle (``edited``), so from the second run on a scene's generators come
    from the expansion cache, as in a session; ``bench_revision.py`` times the solve with and
    without it.
    """
    from jetsolve.scene.document import parse_scene
    from jetsolve.scene.pipeline import solve_scene
    from jetsolve.trace.scene_lines import (
        PreviewSettings,
        coarse_lines,
        iter_scene_batches,
        scene_velocity,
    )

    def full_pass(solution, settings, field):
        settings = PreviewSettings(**{**settings.__dict__, "field": field})
        t0 = time.perf_counter()
        lines = [line for batch in iter_scene_batches(solution, settings) for line in batch]
        return 1000 * (time.perf_counter() - t0), len(lines)

    print(
        "| scene | parse | solve + report | coarse pass | grid build | full pass, grid "
        "| full pass, exact | full pass, Python reference (runs) | reference / compiled exact |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for case in cases:
        lines_wanted = case.settings["maxLines"]
        settings = PreviewSettings(
            max_lines=lines_wanted, density=case.settings.get("density", 24.0), max_steps=4000
        )
        rows = []
        for k in range(runs + 2):  # the first two warm caches up
            doc = edited(case.scene, k)
            t = [time.perf_counter()]
            scene = parse_scene(doc)
            t.append(time.perf_counter())
            solution = solve_scene(scene)
            solution.report()
            t.append(time.perf_counter())
            coarse_lines(solution, 12)
            t.append(time.perf_counter())
            scene_velocity(solution, "grid")
            t.append(time.perf_counter())
            grid_ms, _ = full_pass(solution, settings, "grid")
            exact_ms, _ = full_pass(solution, settings, "exact")
            rows.append(list(1000 * np.diff(t)) + [grid_ms, exact_ms])
        med = np.median(np.array(rows[2:]), axis=0)
        ref = [
            full_pass(solve_scene(edited(case.scene, k)), settings, "reference")[0]
            for k in range(reference_runs)
        ]
        ref_ms = statistics.median(ref) if ref else float("nan")
        print(
            f"| {case.name} | "
            + " | ".join(f"{v:.1f} ms" for v in med)
            + f" | {ref_ms:.0f} ms ({len(ref)}) | {ref_ms / med[5]:.0f}x |",
            flush=True,
        )


def pct(values: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(values), q))


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--edits-2d", type=int, default=200)
    parser.add_argument("--edits-3d", type=int, default=200)
    parser.add_argument("--edits-3d-solved", type=int, default=200)
    parser.add_argument("--burst-rate", type=float, default=60.0)
    parser.add_argument("--burst-seconds", type=float, default=10.0)
    parser.add_argument(
        "--phase-runs",
        type=int,
        default=20,
        help="in-process edits per scene for the phase table (0: none)",
    )
    parser.add_argument(
        "--reference-runs",
        type=int,
        default=1,
        help="runs of the Python reference tracer per scene",
    )
    args = parser.parse_args()

    cases = [
        (
            Case("2D 64 0-jets, 400 lines", scene_2d(), {"maxLines": 400, "density": 90}),
            args.edits_2d,
        ),
        (Case("3D 200 1-jets, 300 lines", scene_3d(), {"maxLines": 300}), args.edits_3d),
        (
            Case("3D 200 solved 1-jets (helix), 300 lines", scene_3d_solved(), {"maxLines": 300}),
            args.edits_3d_solved,
        ),
    ]
    port = free_port()
    url = f"ws://127.0.0.1:{port}/api/session"
    server = start_server(port)
    try:
        print(
            f"server pid {server.pid}, {os.cpu_count()} CPUs, python {sys.version.split()[0]}, "
            f"load average {' / '.join(f'{v:.2f}' for v in os.getloadavg())} at start "
            "(1 / 5 / 15 min)"
        )
        asyncio.run(timed_edits(url, cases[0][0], 1, 0))  # warm-up: imports, caches
        print(
            "| scene | edits | lines (median) | first batch median / p95 (ms) "
            "| done median / p95 (ms) | server done median (ms) | CPU time stolen |"
        )
        print("| --- | --- | --- | --- | --- | --- | --- |")
        meter = StealMeter()
        for case, edits in cases:
            if edits <= 0:
                continue
            meter.restart()
            t = asyncio.run(timed_edits(url, case, edits, 1))
            share = meter.share()
            first = [e.first_batch_ms for e in t]
            done = [e.done_ms for e in t]
            print(
                f"| {case.name} | {edits} | {statistics.median(e.lines for e in t):.0f} | "
                f"{statistics.median(first):.1f} / {pct(first, 95):.1f} | "
                f"{statistics.median(done):.1f} / {pct(done, 95):.1f} | "
                f"{statistics.median(e.server_ms for e in t):.1f} | "
                f"{'?' if share is None else f'{100 * share:.0f} %'} |",
                flush=True,
            )
        if args.burst_seconds > 0:
            before = rss_mib(server.pid)
            b = burst(url, cases[0][0], args.burst_rate, args.burst_seconds, 1)
            result = asyncio.run(b)
            after = rss_mib(server.pid)
            print()
            print(
                f"burst ({cases[0][0].name}): {result['sent']} edits at {args.burst_rate:g}/s "
                f"in {result['sent_s']:.1f} s; "
                f"{result['done']} done, {result['dropped']} dropped, "
                f"last revision done: {result['last_done']}, "
                f"drained after {result['drained_s']:.1f} s; "
                f"server RSS {before:.1f} MiB before, {after:.1f} MiB after"
            )
    finally:
        server.terminate()
        server.wait(timeout=10)
    if args.phase_runs > 0:
        print()
        print(
            f"in-process phases, median of {args.phase_runs} edits, "
            f"load average {os.getloadavg()[0]:.2f}:"
        )
        phase_table([case for case, _ in cases], args.phase_runs, args.reference_runs)
    print(
        f"load average {' / '.join(f'{v:.2f}' for v in os.getloadavg())} at the end "
        "(1 / 5 / 15 min)"
    )


if __name__ == "__main__":
    main()
