"""Benchmark of frame deformation: the grid method against the exact paths, same process.

Goals (issue 22): a 2D 256^2 deform preview under 50 ms per edit with 50 particles; a 3D 128^3
frame deformed by 200 1-jets in under 10 s (compiled, truncated kernels).

Cases (seed 0, ``common.random_jets``: uniform positions in the unit box, standard-normal p and
trace-free mu, sigma 0.1, truncation 1e-9; the edit time T makes the fastest particle move
``DISPLACEMENT`` of the box):

- 2D preview: ``jetsolve.deform.preview.deformed_slice`` of a 256^2 density (a few Gaussian
  puffs) on 256^2 pixels, 8 RK4 steps, as ``POST /api/deformations/preview`` runs it (no
  check against exact paths; the frame's spline kept between edits, as the server keeps it).
  Each edit is a new field (one momentum changed by 1 %), so the velocity grid and the
  particle binning are redone each time. The median of ``REPEATS`` edits after one warm-up.
  Exact: every pixel's path through the field (``flow_map``) and the same cubic sampling, one
  run.
- 3D frame: ``deform_frame(method="grid")`` of a 128^3 frame (density and a velocity), 16
  steps, the whole call (map, check, sampling, push-forward, report). Exact: the same work on
  ``EXACT_SUBSET`` samples spread over the frame, extrapolated to all of them (a full exact run
  takes tens of minutes).

Wall times are of this process on a shared machine; the CPU time (all threads of the process)
is given beside them, since under load it stays near what the call takes alone on one core.

The accuracy columns compare the grid method's preimages with the exact ones at the samples
the exact run did, in cells of the frame.

    nice .venv/bin/python bench/bench_deform.py [--quick]
"""

from __future__ import annotations

# common first: it applies --blas-threads before numpy is loaded.
from common import load_line, machine_header, markdown_table, parser, random_jets  # isort: skip

import time

import numpy as np

from jetsolve.deform.flow import SteadyField, flow_map
from jetsolve.deform.frame import _sample, deform_frame
from jetsolve.deform.grid_flow import backward_map
from jetsolve.deform.preview import deformed_slice, scalar_spline
from jetsolve.field.jet_field import JetField
from jetsolve.formats.frame import Frame

SIGMA = 0.1
DISPLACEMENT = 0.05
REPEATS = 10
EXACT_SUBSET = 4096


def _field(n, dim, edit=0):
    q, p, mu = random_jets(n, dim, 1.0, seed=0)
    p = p.copy()
    p[edit % n] *= 1.0 + 0.01 * edit
    return SteadyField(JetField(q, p, mu, sigma=SIGMA, backend="numba"))


def _edit_time(field, dim):
    probe = np.random.default_rng(1).uniform(0, 1, (4096, dim))
    u, _ = field.velocity_and_gradient(probe, 0.0)
    return DISPLACEMENT / float(np.linalg.norm(u, axis=1).max())


def _puffs(n, dim):
    axes = [(np.arange(n) + 0.5) / n] * dim
    mesh = np.meshgrid(*axes, indexing="ij")
    rng = np.random.default_rng(2)
    density = np.zeros([n] * dim)
    for _ in range(6):
        centre = rng.uniform(0.2, 0.8, dim)
        r2 = sum((m - c) ** 2 for m, c in zip(mesh, centre))
        density += np.exp(-r2 / (2 * 0.06**2))
    return density


def bench_2d(n: int, particles: int, repeats: int) -> list:
    frame = Frame(np.zeros(2), np.ones(2), None, {"density": _puffs(n, 2)})
    field = _field(particles, 2)
    T = _edit_time(field, 2)
    spline = scalar_spline(frame, "density")
    deformed_slice(field, frame, "density", T, 8, (n, n), spline=spline)  # compile and warm
    times, cpu = [], []
    for edit in range(1, repeats + 1):
        f = _field(particles, 2, edit)
        c0, t0 = time.process_time(), time.perf_counter()
        out = deformed_slice(f, frame, "density", T, 8, (n, n), spline=spline)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    grid = float(np.median(times))
    x = frame.points()
    t0 = time.perf_counter()
    exact = flow_map(_field(particles, 2, repeats), x, -T, 8, start=T)
    _sample(frame.scalars["density"], frame, exact.points)
    slow = time.perf_counter() - t0
    y, _, _ = backward_map(_field(particles, 2, repeats), [x[::n, 0], x[:n, 1]], T, 8)
    err = float(np.linalg.norm(y - exact.points, axis=1).max()) * n
    return [
        f"2D preview {n}^2, {particles} 1-jets, 8 steps",
        f"{grid * 1e3:.1f} ms (median of {repeats}; {min(times) * 1e3:.1f}-"
        f"{max(times) * 1e3:.1f}); CPU {np.median(cpu) * 1e3:.1f} ms",
        f"{slow * 1e3:.0f} ms",
        f"{slow / grid:.1f}x",
        f"{err:.2g} cell (all {n * n} pixels)",
        f"map {out.check.lattice}, grid {out.check.velocity_grid}, h {out.check.cell:.4g}",
    ]


def bench_3d(n: int, particles: int) -> list:
    rng = np.random.default_rng(3)
    velocity = rng.normal(size=(n, n, n, 3)) * 0.1
    frame = Frame(np.zeros(3), np.ones(3), velocity, {"density": _puffs(n, 3)})
    field = _field(particles, 3)
    T = _edit_time(field, 3)
    small = Frame(np.zeros(3), np.ones(3), velocity[:16, :16, :16], {"d": _puffs(16, 3)})
    deform_frame(field, small, T, 16)  # compile and warm
    f = _field(particles, 3, 1)
    c0, t0 = time.process_time(), time.perf_counter()
    _, report = deform_frame(f, frame, T, 16)
    grid = time.perf_counter() - t0
    grid_cpu = time.process_time() - c0
    x = frame.points()
    subset = np.random.default_rng(4).choice(len(x), EXACT_SUBSET, replace=False)
    t0 = time.perf_counter()
    exact = flow_map(_field(particles, 3, 1), x[subset], -T, 16, start=T)
    for k in range(3):
        _sample(velocity[..., k], frame, exact.points)
    _sample(frame.scalars["density"], frame, exact.points)
    slow = (time.perf_counter() - t0) * len(x) / EXACT_SUBSET
    axes = [(np.arange(n) + 0.5) / n] * 3
    y, _, _ = backward_map(_field(particles, 3, 1), axes, T, 16)
    err = float(np.linalg.norm(y[subset] - exact.points, axis=1).max()) * n
    m = report.map
    return [
        f"3D frame {n}^3 (density, velocity), {particles} 1-jets, 16 steps",
        f"{grid:.2f} s (1 run); CPU {grid_cpu:.2f} s",
        f"{slow:.0f} s (from {EXACT_SUBSET} samples)",
        f"{slow / grid:.0f}x",
        f"{err:.2g} cell ({EXACT_SUBSET} samples); det Q {report.det_min:.4f}-{report.det_max:.4f}",
        f"map {tuple(m['lattice']) if m['lattice'] else 'per sample'}, grid "
        f"{tuple(m['velocityGrid'])}, h {m['cell']:.4g}",
    ]


def main() -> None:
    args = parser(__doc__.splitlines()[0]).parse_args()
    print(machine_header())
    rows = []
    if args.quick:
        rows.append(bench_2d(64, 50, 3))
        rows.append(bench_3d(24, 20))
    else:
        rows.append(bench_2d(256, 50, REPEATS))
        print(f"- after 2D: {load_line()}")
        rows.append(bench_3d(128, 200))
    print(f"- at the end: {load_line()}")
    print()
    headers = ["case", "grid method", "exact paths", "speed-up", "largest preimage error", "map"]
    print(markdown_table(headers, rows))


if __name__ == "__main__":
    main()
