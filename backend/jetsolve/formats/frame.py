"""Simulation frames: a velocity grid and named scalars (density, temperature, ...) together.

NPZ frames extend our velocity archive (:mod:`jetsolve.formats.npz`): ``velocity`` (NX, NY[, NZ],
d) and/or ``density`` (NX, NY[, NZ]), any other array of the grid's shape carried as a scalar of
that name, ``bounds_min``, ``bounds_max``, ``sampling`` = "cell", ``format_version`` = 1; all
float32, cell-centred, 'ij' order. Either the velocity or the scalars may be absent.
"""

from __future__ import annotations

import math
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from jetsolve.formats.npz import MAX_SAMPLES

__all__ = ["Frame", "read_npz_frame", "write_npz_frame"]

#: Keys of an NPZ frame that are not scalars.
_RESERVED = {
    "velocity",
    "bounds_min",
    "bounds_max",
    "sampling",
    "format_version",
    "axis_order",
    "up_axis",
    "handedness",
    "units",
}


@dataclass(frozen=True)
class Frame:
    """One simulation frame on a cell-centred grid: a velocity and/or named scalars.

    ``velocity`` has shape (*resolution, d); each scalar has shape resolution. Sample i of
    axis k sits at ``bounds_min[k] + (i + 0.5) * (bounds_max[k] - bounds_min[k]) / N_k``.
    """

    bounds_min: np.ndarray
    bounds_max: np.ndarray
    velocity: np.ndarray | None = None
    scalars: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        lo = np.asarray(self.bounds_min, dtype=float)
        hi = np.asarray(self.bounds_max, dtype=float)
        if self.velocity is None and not self.scalars:
            raise ValueError("the frame holds neither a velocity nor a scalar (e.g. density)")
        if lo.shape != hi.shape or lo.ndim != 1 or lo.size not in (2, 3):
            raise ValueError(f"bounds must be two vectors of 2 or 3 numbers, got {lo} and {hi}")
        if not np.all(hi > lo):
            raise ValueError(f"bounds_max must exceed bounds_min on every axis: {lo} .. {hi}")
        d = lo.size
        shape = None
        if self.velocity is not None:
            v = np.asarray(self.velocity)
            if v.ndim != d + 1 or v.shape[-1] != d:
                raise ValueError(f"velocity must have shape (*resolution, {d}), got {v.shape}")
            shape = v.shape[:-1]
            _check_finite("velocity", v)
        for name, values in self.scalars.items():
            s = np.asarray(values)
            if s.ndim != d:
                raise ValueError(f"scalar {name!r} must have {d} axes, got shape {s.shape}")
            if shape is not None and s.shape != shape:
                raise ValueError(
                    f"scalar {name!r} has shape {s.shape} but the grid is {shape}: "
                    "every array of a frame must share one grid"
                )
            shape = s.shape
            _check_finite(f"scalar {name!r}", s)
        object.__setattr__(self, "bounds_min", lo)
        object.__setattr__(self, "bounds_max", hi)
        object.__setattr__(self, "scalars", MappingProxyType(dict(self.scalars)))

    @property
    def dim(self) -> int:
        return self.bounds_min.size

    @property
    def resolution(self) -> tuple:
        if self.velocity is not None:
            return tuple(np.shape(self.velocity)[:-1])
        return tuple(np.shape(next(iter(self.scalars.values()))))

    @property
    def spacing(self) -> np.ndarray:
        return (self.bounds_max - self.bounds_min) / np.array(self.resolution)

    def points(self) -> np.ndarray:
        """Cell centres in 'ij' order, shape (prod(resolution), d)."""
        axes = [
            self.bounds_min[k] + (np.arange(n) + 0.5) * self.spacing[k]
            for k, n in enumerate(self.resolution)
        ]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)


def _check_finite(what: str, values: np.ndarray) -> None:
    if not np.all(np.isfinite(values)):
        bad = np.argwhere(~np.isfinite(values))[0]
        raise ValueError(
            f"{what} holds NaN or infinity (first at index {tuple(int(i) for i in bad)})"
        )


#: Arrays of a frame's size an NPZ frame may inflate to: the velocity and this many more.
MAX_SCALARS = 8


def _check_inflated_size(path: Path, max_samples: int) -> None:
    """Refuse, before decompressing, an archive inflating past a velocity and ``MAX_SCALARS``
    scalars of ``max_samples`` float64 samples each."""
    if not zipfile.is_zipfile(path):
        return  # np.load says what it is
    most = (3 + MAX_SCALARS) * 8 * max_samples + (1 << 20)
    with zipfile.ZipFile(path) as archive:
        total = sum(info.file_size for info in archive.infolist())
    if total > most:
        raise ValueError(
            f"{path}: the archive inflates to {total:,} bytes; a frame of at most "
            f"{max_samples:,} samples and {MAX_SCALARS} scalars takes at most {most:,}"
        )


def read_npz_frame(path, *, max_samples: int | None = MAX_SAMPLES) -> Frame:
    """Read a frame (velocity and/or scalars) from an NPZ archive.

    ``max_samples`` bounds the grid (None: no limit); the archive's inflated size is checked
    against it before anything is decompressed.
    """
    path = Path(path)
    if max_samples is not None:
        _check_inflated_size(path, max_samples)
    try:
        archive = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable NPZ archive ({exc})") from None
    with archive as z:
        for key in ("bounds_min", "bounds_max"):
            if key not in z.files:
                raise ValueError(f"{path}: no {key!r} array: the box the samples cover is needed")
        sampling = str(z["sampling"]) if "sampling" in z.files else "cell"
        if sampling != "cell":
            raise ValueError(f"{path}: sampling {sampling!r}: frames are cell-centred")
        lo, hi = np.asarray(z["bounds_min"], float), np.asarray(z["bounds_max"], float)
        velocity = np.asarray(z["velocity"]) if "velocity" in z.files else None
        scalars = {}
        for key in z.files:
            if key in _RESERVED:
                continue
            values = z[key]
            if values.ndim != lo.size:
                raise ValueError(
                    f"{path}: array {key!r} of shape {values.shape} is neither the velocity nor "
                    f"a scalar on the {lo.size}D grid"
                )
            scalars[key] = values
    if velocity is not None and not np.issubdtype(velocity.dtype, np.floating):
        raise ValueError(f"{path}: velocity must hold floats, got {velocity.dtype}")
    grids = [np.shape(velocity)[:-1]] if velocity is not None else []
    grids += [np.shape(s) for s in scalars.values()]
    if max_samples is not None and any(math.prod(g) > max_samples for g in grids):
        raise ValueError(f"{path}: the grid holds more than {max_samples:,} samples")
    return Frame(lo, hi, velocity, scalars)


def write_npz_frame(path, frame: Frame) -> None:
    """Write ``frame`` as an NPZ archive with the keys the reader takes (float32 arrays)."""
    path = Path(path)
    arrays = {name: np.asarray(values, dtype=np.float32) for name, values in frame.scalars.items()}
    if frame.velocity is not None:
        arrays["velocity"] = np.asarray(frame.velocity, dtype=np.float32)
    with path.open("wb") as out:
        np.savez(
            out,
            bounds_min=frame.bounds_min,
            bounds_max=frame.bounds_max,
            sampling=np.array("cell"),
            format_version=np.array(1),
            **arrays,
        )
