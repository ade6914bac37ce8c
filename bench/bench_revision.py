"""The server's work for one drag step of a live session, in process, on the example presets.

A drag step is a revision whose scene differs from the last one only in one particle's position
(a preset made of generators only gets a constrained 0-jet at its bounds' centre, as
``bench_drag.mjs`` does). Per step it times what ``app/session/job.py`` does before the first
lines can go out: parse the document, solve it (elements expanded, momenta solved), build and
encode the solve message, trace and encode the coarse pass, on the session's numba threads
(``KERNEL_THREADS``) and one BLAS thread, as the server runs it. Each preset runs twice in the same
process, alternating edit by edit: with the expansion cache
(``jetsolve/scene/expansion_cache.py``, the live path) and with the cache emptied before each
edit (the baseline: every element expanded again). Medians over ``--edits`` steps;
speed-up = baseline / cached.

    .venv/bin/python bench/bench_revision.py [--edits 40] [--presets tornado,curve-twist,...]
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault(
    "OPENBLAS_NUM_THREADS", "1"
)  # as the server does (app/__main__.py), before numpy loads

import common  # noqa: E402  (machine report, steal meter, the drag step)

from app.core.settings import Settings  # noqa: E402
from app.models.session import solve_message  # noqa: E402
from app.session.binary import encode_batch  # noqa: E402
from app.session.job import KERNEL_THREADS  # noqa: E402
from app.session.solve_text import SolveTextEncoder  # noqa: E402
from jetsolve.field._pair_sums import kernel_threads
from jetsolve.scene import expansion_cache as expansion_cache
from jetsolve.scene.document import parse_scene
from jetsolve.scene.pipeline import solve_scene
from jetsolve.trace.scene_lines import COARSE_LINES, coarse_lines

ROOT = Path(__file__).resolve().parent.parent
PHASES = ("parse", "solve", "solve message", "coarse pass", "total")


#: The server's limit on constrained particles (the session's ``max_constrained``).
MAX_PARTICLES = Settings().max_particles


def with_dragged_particle(doc: dict) -> dict:
    """The preset, with a particle to drag (a 0-jet at the bounds' centre when it has none)."""
    doc = copy.deepcopy(doc)
    if not doc.get("particles"):
        centre = [0.5 * (lo + hi) for lo, hi in zip(doc["bounds"]["min"], doc["bounds"]["max"])]
        velocity = [0.5] + [0.0] * (len(centre) - 1)
        doc["particles"] = [
            {
                "id": "dragged",
                "position": centre,
                "sigma": 0.5,
                "order": 0,
                "targetVelocity": velocity,
            }
        ]
    return doc


def one_revision(doc: dict, revision: int, encoder: SolveTextEncoder) -> dict[str, float]:
    t0 = time.perf_counter()
    scene = parse_scene(doc)
    t1 = time.perf_counter()
    with kernel_threads(KERNEL_THREADS[scene.dim]):
        solution = solve_scene(scene, max_constrained=MAX_PARTICLES)
        t2 = time.perf_counter()
        particles = solution.to_document()["particles"]
        encoder.encode(solve_message(revision, particles, solution.report()))
        t3 = time.perf_counter()
        lines = coarse_lines(solution, COARSE_LINES, seed=0, field="grid")
        encode_batch(
            revision=revision, batch=0, first_line=0, kind="coarse", dim=scene.dim, lines=lines
        )
        t4 = time.perf_counter()
    return {
        "parse": t1 - t0,
        "solve": t2 - t1,
        "solve message": t3 - t2,
        "coarse pass": t4 - t3,
        "total": t4 - t0,
    }


def run(name: str, edits: int) -> list[list[str]]:
    doc = with_dragged_particle(json.loads((ROOT / "examples" / f"{name}.json").read_text()))
    # one encoder per mode, as one per session: each sees every step move the particle once
    encoders = {"cached": SolveTextEncoder(), "baseline": SolveTextEncoder()}
    times = {"cached": {p: [] for p in PHASES}, "baseline": {p: [] for p in PHASES}}
    for k in range(3):  # compile and warm both paths
        for encoder in encoders.values():
            one_revision(common.edited(doc, k), k, encoder)
    for k in range(edits):
        for mode in ("baseline", "cached") if k % 2 else ("cached", "baseline"):
            if mode == "baseline":
                expansion_cache.clear()
            step = common.edited(doc, 3 + k)
            for phase, t in one_revision(step, 3 + k, encoders[mode]).items():
                times[mode][phase].append(t)
    rows = []
    for phase in PHASES:
        base = statistics.median(times["baseline"][phase])
        ours = statistics.median(times["cached"][phase])
        rows.append(
            [
                name if phase == "parse" else "",
                phase,
                common.fmt_time(base),
                common.fmt_time(ours),
                common.fmt_ratio(base, ours),
            ]
        )
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--edits", type=int, default=40, help="drag steps per preset and mode (default 40)"
    )
    parser.add_argument(
        "--presets",
        default="tornado,curve-twist,ring-vortex-3d,closed-loop-2d",
        help="comma-separated names from examples/ (default: the presets with generators)",
    )
    args = parser.parse_args()
    if args.edits < 1:
        parser.error(f"--edits must be >= 1, got {args.edits}")
    names = [n for n in args.presets.split(",") if n]
    missing = [n for n in names if not (ROOT / "examples" / f"{n}.json").exists()]
    if missing or not names:
        parser.error(f"--presets: no examples/{missing[0] if missing else '(empty)'}.json")
    print("### One drag step of a live session, in process (`bench/bench_revision.py`)\n")
    print(common.machine_header())
    rows = []
    for name in names:
        rows += run(name, args.edits)
    print()
    print(
        common.markdown_table(
            [
                "preset",
                "phase",
                "baseline (cache emptied)",
                "jetsolve (expansion cache)",
                "speed-up",
            ],
            rows,
        )
    )
    print(
        f"\nmedians of {args.edits} drag steps per mode, alternated; "
        f"{common.load_line()} at the end"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
