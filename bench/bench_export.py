"""Benchmark of field exports: 128^3 grids from 1000 3D particles to VDB, FGA and other formats.

Case: 1000 3D 1-jets uniform in a box of side 20 sigma (seed 0, the particles
of bench_sample.py case A), sampled on a 128^3 cell-centred grid over the box
(128^3 is also Unreal's largest FGA).  Rows "export_field" are the whole path
the CLI and the API run (sampling, finite-difference divergence, analytic
divergence probe, axis preset, writing to a temporary file and renaming);
rows "write only" export the already sampled grid (``export_velocity``), so
the difference is the sampling.  VDB runs the OpenVDB binding in the system
Python in a subprocess: its own peak RSS (measured inside the worker) is
reported separately.

Run: ``.venv/bin/python bench/bench_export.py [--quick]``.
"""

from __future__ import annotations

# common first: it applies --blas-threads before numpy is loaded.
from common import (  # isort: skip
    MEMORY_METHOD,
    PeakMemory,
    fmt_bytes,
    fmt_time,
    load_line,
    machine_header,
    markdown_table,
    parser,
    random_jets,
    timed,
)

import tempfile
from pathlib import Path

from jetsolve.export.fields import export_field, export_velocity
from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.vdb import vdb_status, write_vdb

SIGMA = 1.0
BOX = 20.0
#: (format, preset) of the full export_field rows.
FULL = (("vdb", "houdini"), ("fga", "unreal"))
#: Formats of the write-only rows.
WRITE_ONLY = (
    ("vdb", "houdini"),
    ("fga", "unreal"),
    ("vf", "unity"),
    ("vti", "identity"),
    ("npz", "identity"),
)


def main(argv=None) -> None:
    args = parser(__doc__.splitlines()[0]).parse_args(argv)
    res = 24 if args.quick else 128
    q, p, mu = random_jets(1000, 3, BOX, seed=0)
    field = JetField(q, p, mu, SIGMA)
    grid = GridSpec((res,) * 3, [0.0] * 3, [BOX] * 3)
    vdb = vdb_status()
    formats_ok = [(f, pr) for f, pr in FULL if f != "vdb" or vdb.available]
    print("## Export benchmark" + (" (--quick)" if args.quick else ""))
    print()
    print(machine_header())
    print(f"- OpenVDB: {vdb.reason}")
    print()
    field.velocity(q[:64] + 0.1)  # compile / cache load of the evaluator outside the timings
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-export-") as tmp:
        out = Path(tmp)
        with PeakMemory() as mem:
            sampled = timed(lambda: sample_velocity(field, grid), 1)
        velocity = sampled.value
        rows.append(
            [
                "sample_velocity only",
                f"{res}^3",
                "-",
                fmt_time(sampled.median),
                fmt_bytes(mem.bytes),
                "-",
                "-",
                "-",
            ]
        )
        for fmt, preset in formats_ok:
            path = out / f"full.{fmt}"
            with PeakMemory() as mem:
                t = timed(
                    lambda path=path, preset=preset: export_field(field, grid, path, preset=preset),
                    1,
                )
            report = t.value
            rows.append([
                f"export_field -> {fmt}", f"{res}^3", preset, fmt_time(t.median),
                fmt_bytes(mem.bytes), "as below" if fmt == "vdb" else "-", fmt_bytes(report.bytes),
                f"{report.fd_max_abs_div:.2e} / {report.analytic_max_abs_div:.1e}",
            ])  # fmt: skip
        worker = {}
        if vdb.available:
            host = ExportGrid(velocity, grid.bounds_min, grid.bounds_max, grid_name="vel")
            with PeakMemory() as mem:
                t = timed(lambda: write_vdb(out / "direct.vdb", host), 1)
            worker = t.value
            rows.append([
                "write_vdb (worker only)", f"{res}^3", "houdini", fmt_time(t.median),
                fmt_bytes(mem.bytes), fmt_bytes(worker["peak_rss_bytes"]),
                fmt_bytes((out / "direct.vdb").stat().st_size), "-",
            ])  # fmt: skip
        for fmt, preset in WRITE_ONLY:
            if fmt == "vdb" and not vdb.available:
                continue
            path = out / f"write.{fmt}"
            with PeakMemory() as mem:
                t = timed(
                    lambda path=path, preset=preset: export_velocity(
                        velocity, grid.bounds_min, grid.bounds_max, path, preset=preset
                    ),
                    1,
                )
            rows.append([
                f"write only -> {fmt}", f"{res}^3", preset, fmt_time(t.median),
                fmt_bytes(mem.bytes), fmt_bytes(worker["peak_rss_bytes"]) if fmt == "vdb" else "-",
                fmt_bytes(t.value.bytes), "-",
            ])  # fmt: skip
    headers = [
        "step",
        "grid",
        "preset",
        "time",
        "peak memory (this process)",
        "peak RSS of the VDB worker",
        "file size",
        "max |div u| FD / analytic",
    ]
    print(markdown_table(headers, rows))
    print()
    print(
        f"1000 3D 1-jets, sigma {SIGMA:g}, box {BOX:g}^3, float32 samples; one run each. "
        f"Memory: {MEMORY_METHOD}. "
        "The VDB worker's peak is its own max RSS (getrusage in the worker, interpreter and "
        "binding included). "
        f"FD divergence: finite differences on the grid (h = {BOX / res:.3g} sigma); "
        f"analytic: at the probe points. {load_line()}."
    )


if __name__ == "__main__":
    main()
