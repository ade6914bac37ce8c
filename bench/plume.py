"""Smoke-plume velocity fields from a real fluid simulation (PhiFlow 3.4, numpy backend, CPU).

The benchmark of ``jetsolve.fit.projection`` needs realistic input: a buoyant smoke plume rising
from a spherical inflow near the bottom of a closed box (PhiFlow's ``smoke_plume`` demo set-up),
semi-Lagrangian / MacCormack advection and a pressure projection every step.  The staggered
(MAC) velocity of the last step is averaged to the cell centres (``StaggeredGrid.at_centers``),
which is what jetsolve's cell-centred grids hold.

Results are cached outside the repository (``~/.cache/jetfield-bench/``, or
``$JETFIELD_BENCH_CACHE``) under a name that spells every parameter, and regenerated when
missing.  PhiFlow is the optional ``bench`` extra (``bash scripts/bench-setup.sh``); it is
imported only when a field has to be generated.

Units: the simulation runs in cell units (cell size 1, dt = 1); the saved field keeps
that velocity (cells per step) and puts the grid in the box [0, res]^d, so one voxel is
one world unit.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Inflow density added per step, buoyancy per unit density (PhiFlow's smoke_plume demo values).
INFLOW_RATE = 0.2
BUOYANCY = 0.5


@dataclass(frozen=True)
class PlumeSpec:
    dim: int
    res: int
    steps: int
    #: The simulation runs at res / upsample and the result is trilinearly upsampled to res
    #: (1 = simulated at full resolution).  Used only when a full-resolution run is too slow.
    upsample: int = 1

    @property
    def sim_res(self) -> int:
        return self.res // self.upsample

    @property
    def name(self) -> str:
        up = f"-up{self.upsample}" if self.upsample != 1 else ""
        return f"plume-{self.dim}d-{self.res}-steps{self.steps}{up}-phiflow3.4.npz"

    def describe(self) -> str:
        size = "^".join((str(self.sim_res), str(self.dim)))
        text = (
            f"PhiFlow smoke plume, {size} cells, {self.steps} steps "
            f"(dt 1, inflow {INFLOW_RATE}, buoyancy {BUOYANCY})"
        )
        if self.upsample != 1:
            text += f", trilinearly upsampled x{self.upsample} to {self.res}^{self.dim}"
        return text


def cache_dir() -> Path:
    return Path(os.environ.get("JETFIELD_BENCH_CACHE", Path.home() / ".cache" / "jetfield-bench"))


def load_plume(spec: PlumeSpec, log=print) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """(velocity (*res, d) float32, bounds_min, bounds_max, info) from the cache.

    A field missing from the cache is simulated and cached first.
    """
    path = cache_dir() / spec.name
    if not path.exists():
        log(f"{path.name}: not cached; simulating ({spec.describe()})")
        started = time.perf_counter()
        velocity = simulate(spec, log)
        seconds = time.perf_counter() - started
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        np.savez(tmp, velocity=velocity, seconds=np.array(seconds))
        tmp.replace(path)
        log(f"{path.name}: simulated in {seconds:.1f} s, cached in {path.parent}")
    with np.load(path) as z:
        velocity = z["velocity"]
        seconds = float(z["seconds"])
    lo = np.zeros(spec.dim)
    hi = np.full(spec.dim, float(spec.res))
    return (
        velocity,
        lo,
        hi,
        {"path": str(path), "simulationSeconds": seconds, "description": spec.describe()},
    )


def simulate(spec: PlumeSpec, log=print) -> np.ndarray:
    """Run the plume; velocity at the cell centres, shape (*res, d), float32, 'ij' order."""
    try:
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
    except ImportError:
        sys.exit(
            "PhiFlow is not installed: "
            "run `bash scripts/bench-setup.sh` (the optional 'bench' extra)"
        )
    _index_overflow_workaround()
    names = "xyz"[: spec.dim]
    n = spec.sim_res
    cells = {a: n for a in names}
    bounds = Box(**{a: n for a in names})
    velocity = StaggeredGrid(0, extrapolation.ZERO, bounds=bounds, **cells)
    smoke = CenteredGrid(0, extrapolation.BOUNDARY, bounds=bounds, **cells)
    centre = {a: n / 2 for a in names}
    centre["y"] = n * 0.12  # y is up, as in PhiFlow's demos
    inflow = INFLOW_RATE * resample(
        Sphere(center=vec(**centre), radius=n * 0.08), to=smoke, soft=True
    )
    up = vec(**{a: (BUOYANCY if a == "y" else 0.0) for a in names})
    pressure = None
    started = time.perf_counter()
    for step in range(spec.steps):
        smoke = advect.mac_cormack(smoke, velocity, 1) + inflow
        velocity = advect.semi_lagrangian(velocity, velocity, 1) + resample(smoke * up, to=velocity)
        velocity, pressure = fluid.make_incompressible(
            velocity,
            (),
            Solve("CG", 1e-4, 1e-4, x0=pressure, max_iterations=5000, rank_deficiency=0),
        )
        if (step + 1) % max(1, spec.steps // 10) == 0 or step + 1 == spec.steps:
            elapsed = time.perf_counter() - started
            eta = elapsed / (step + 1) * (spec.steps - step - 1)
            log(f"  step {step + 1}/{spec.steps}, {elapsed:.0f} s, ETA {eta:.0f} s")
    v = velocity.at_centers().values.numpy(",".join(names) + ",vector").astype(np.float64)
    if spec.upsample != 1:
        v = _upsample(v, spec.res)
    return v.astype(np.float32)


def _index_overflow_workaround() -> None:
    """phiml 1.16 ravels (row, column) pairs of the pressure matrix in int32: from 48^3 cells on
    (row * columns > 2^31) the index wraps and the 64^3 solve fails with "index ... out of
    bounds".  Casting to int64 before numpy.ravel_multi_index fixes it without changing any
    result."""
    from phiml.backend import _numpy_backend

    backend = _numpy_backend.NumPyBackend
    if getattr(backend.ravel_multi_index, "_jetfield_int64", False):
        return
    original = backend.ravel_multi_index

    def ravel_multi_index(self, multi_index, shape, mode="undefined"):
        return original(self, np.asarray(multi_index).astype(np.int64), shape, mode)

    ravel_multi_index._jetfield_int64 = True
    backend.ravel_multi_index = ravel_multi_index


def _upsample(v: np.ndarray, res: int) -> np.ndarray:
    """Linear interpolation of a cell-centred grid onto a finer cell-centred grid, same box."""
    from scipy.interpolate import RegularGridInterpolator

    dim = v.ndim - 1
    n = v.shape[0]
    coarse = (np.arange(n) + 0.5) / n
    fine = (np.arange(res) + 0.5) / res
    interp = RegularGridInterpolator([coarse] * dim, v, bounds_error=False, fill_value=None)
    mesh = np.meshgrid(*([np.clip(fine, coarse[0], coarse[-1])] * dim), indexing="ij")
    return interp(np.stack([m.ravel() for m in mesh], axis=1)).reshape(*([res] * dim), dim)


# Generate (or check) the cached fields: python bench/plume.py DIM RES STEPS [UPSAMPLE]
if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:]]
    v, lo, hi, info = load_plume(PlumeSpec(*args))
    print(info, v.shape, float(np.abs(v).max()))
