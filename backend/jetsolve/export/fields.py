"""From a field (or a sampled grid) to a file in any format, with a report.

Steps: sample on the cell-centred grid (in slabs, with progress and cancel),
normalise if asked (scale = 1 / max |u|, reported), measure |div u| by finite
differences on the exported grid next to the analytic value at a subset of
its points, embed a 2D grid as one Z slice where the format or preset needs
3D, map to the host preset's axes, write to a temporary file and rename.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.formats.axes import AxisPreset, get_preset, map_grid
from jetsolve.formats.divergence import divergence, divergence_stats, vorticity
from jetsolve.formats.fga import fga_warnings
from jetsolve.formats.grid import ExportGrid, slice_2d_as_3d
from jetsolve.formats.registry import FormatSpec, format_for_path, get_format
from jetsolve.formats.temporary import make_temporary
from jetsolve.formats.vti import write_vti

__all__ = [
    "VTI_ARRAYS",
    "PROBE_POINTS",
    "SAMPLING_SHARE",
    "ExportReport",
    "probe_points",
    "export_velocity",
    "export_field",
]

#: Point arrays a VTI export may add next to ``velocity``.
VTI_ARRAYS = ("speed", "vorticity", "divergence")
#: Most points at which the analytic divergence is evaluated.
PROBE_POINTS = 4096
#: Share of the progress bar given to sampling (the rest is writing).
SAMPLING_SHARE = 0.95


@dataclass(frozen=True)
class ExportReport:
    """What an export wrote and what the discretisation did.

    Divergences are in scene units (before the preset's length scale) on the
    exported values: ``fd_*`` by finite differences on the grid,
    ``analytic_max_abs_div`` from the field's exact gradient at
    ``analytic_probe_points`` grid points (None for grids without a field).
    ``fd_relative_div`` is max |div u| x min(h) / max |u|.
    """

    format: str
    path: str
    resolution: tuple
    preset: str
    up_axis: str
    handedness: str
    units: str
    grid_name: str
    bounds_min: tuple
    bounds_max: tuple
    normalized: bool
    normalization_scale: float
    max_speed: float
    fd_max_abs_div: float
    fd_mean_abs_div: float
    fd_relative_div: float
    analytic_max_abs_div: float | None
    analytic_probe_points: int
    bytes: int
    warnings: tuple
    notes: tuple

    def to_dict(self) -> dict:
        """JSON-ready, camelCase keys."""
        out = {}
        for key, value in asdict(self).items():
            parts = key.split("_")
            camel = parts[0] + "".join(p.title() for p in parts[1:])
            out[camel] = list(value) if isinstance(value, tuple) else value
        return out


def probe_points(grid: GridSpec, max_points: int = PROBE_POINTS) -> np.ndarray:
    """A strided subset of the grid's points, at most ``max_points``: shape (m, d)."""
    n = np.array(grid.resolution)
    stride = 1
    while int(np.prod(-(-n // stride))) > max_points:
        stride += 1
    axes = [
        grid.axis(k)[stride // 2 :: stride]
        if n[k] > stride
        else grid.axis(k)[n[k] // 2 : n[k] // 2 + 1]
        for k in range(grid.dim)
    ]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def _atomic_write(path: Path, write: Callable[[Path], object]) -> int:
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise ValueError(f"output folder {str(directory)!r} does not exist")
    fd, tmp = make_temporary(directory, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(Path(tmp))
        size = Path(tmp).stat().st_size
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return size


def _resolve(path, fmt: str | None) -> FormatSpec:
    spec = get_format(fmt) if fmt is not None else format_for_path(path)
    if spec.kind != "grid":
        raise ValueError(f"format {spec.name!r} holds {spec.kind}, not a velocity grid")
    return spec


def export_velocity(
    velocity,
    bounds_min,
    bounds_max,
    path,
    *,
    format: str | None = None,
    preset: str | AxisPreset = "identity",
    normalize: bool = False,
    vti_arrays: Sequence[str] = (),
    vti_encoding: str = "binary",
    analytic_max_abs_div: float | None = None,
    analytic_probe_points: int = 0,
) -> ExportReport:
    """Write a sampled grid (our axes) to ``path``.

    Parameters
    ----------
    velocity : array_like, shape (NX, NY, 2) or (NX, NY, NZ, 3)
        Cell-centred samples in our axes ('ij' order).
    bounds_min, bounds_max : array_like, shape (d,)
    path : str or path-like
        The file to write; its extension picks the format unless ``format`` is given.
    preset : str or AxisPreset
        Host axes (see :mod:`.axes`); "identity" keeps ours.
    normalize : bool
        Scale the field so that max |u| = 1; the scale is reported.
    vti_arrays : sequence of {"speed", "vorticity", "divergence"}
        Extra point arrays of a VTI file (finite differences on the host grid).

    Returns
    -------
    ExportReport
    """
    spec = _resolve(path, format)
    preset = preset if isinstance(preset, AxisPreset) else get_preset(preset)
    unknown = sorted(set(vti_arrays) - set(VTI_ARRAYS))
    if unknown:
        raise ValueError(f"vti_arrays must be among {VTI_ARRAYS}, got {unknown}")
    probe = ExportGrid(velocity, bounds_min, bounds_max)  # validates shapes and bounds
    v = np.asarray(probe.velocity, dtype=np.float32)
    lo, hi = probe.bounds_min, probe.bounds_max
    warnings, notes = [], []
    speed = float(np.sqrt((v.astype(np.float64) ** 2).sum(axis=-1)).max(initial=0.0))
    scale = 1.0
    if normalize:
        if speed > 0:
            scale = 1.0 / speed
            v = (v * np.float32(scale)).astype(np.float32)
        else:
            warnings.append("the field is zero everywhere: nothing to normalise")
    stats = divergence_stats(v, probe.spacing)
    if v.ndim == 3 and (spec.needs_3d or not preset.is_identity):
        v, lo, hi = slice_2d_as_3d(v, lo, hi)
        notes.append("2D field written as one Z slice at z = 0 with the z component 0")
    if v.ndim == 4:
        v, lo, hi = map_grid(preset, v, lo, hi)
    extras = {}
    if spec.name == "vti":
        h = (hi - lo) / np.array(v.shape[:-1])
        if "speed" in vti_arrays:
            extras["speed"] = np.sqrt((v.astype(np.float64) ** 2).sum(axis=-1))
        if "vorticity" in vti_arrays:
            extras["vorticity"] = vorticity(v, h)
        if "divergence" in vti_arrays:
            extras["divergence"] = divergence(v, h)
    host = ExportGrid(
        v, lo, hi, preset.up_axis, preset.handedness, preset.units, preset.grid_name, extras
    )
    if spec.max_size is not None and max(host.resolution) > spec.max_size and spec.name != "fga":
        raise ValueError(
            f"{spec.label} allows at most {spec.max_size} samples per axis, got "
            f"{list(host.resolution)}"
        )
    if spec.name == "fga":
        warnings.extend(fga_warnings(host.velocity))
    if spec.name == "vf":
        notes.append("VFX Graph: set the vector field block's encoding to 'Signed' for float data")
        notes.append(
            f"VF stores no bounds: give the Unity component the box {host.bounds_min.tolist()} .. "
            f"{host.bounds_max.tolist()}"
        )
    if preset.scale != 1.0:
        notes.append(f"bounds scaled by {preset.scale:g} ({preset.units}); velocities unchanged")
    if spec.name == "vti":
        writer = lambda p: write_vti(p, host, vti_encoding)  # noqa: E731
    else:
        writer = lambda p: spec.writer(p, host)  # noqa: E731
    size = _atomic_write(Path(path), writer)
    return ExportReport(
        format=spec.name,
        path=str(path),
        resolution=host.resolution,
        preset=preset.name,
        up_axis=preset.up_axis,
        handedness=preset.handedness,
        units=preset.units,
        grid_name=preset.grid_name,
        bounds_min=tuple(float(x) for x in host.bounds_min),
        bounds_max=tuple(float(x) for x in host.bounds_max),
        normalized=bool(normalize and speed > 0),
        normalization_scale=scale,
        max_speed=speed,
        fd_max_abs_div=stats.max_abs,
        fd_mean_abs_div=stats.mean_abs,
        fd_relative_div=stats.relative,
        analytic_max_abs_div=None if analytic_max_abs_div is None else analytic_max_abs_div * scale,
        analytic_probe_points=int(analytic_probe_points),
        bytes=size,
        warnings=tuple(warnings),
        notes=tuple(notes),
    )


def export_field(
    field,
    grid: GridSpec,
    path,
    *,
    format: str | None = None,
    preset: str | AxisPreset = "identity",
    normalize: bool = False,
    vti_arrays: Sequence[str] = (),
    vti_encoding: str = "binary",
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> ExportReport:
    """Sample ``field`` (a JetField) on ``grid`` and write it; see :func:`export_velocity`.

    ``progress`` gets fractions in [0, 1]; ``should_stop`` is polled between
    sampling slabs and raises :class:`jetsolve.field.sampling.Cancelled`.  Nothing is
    left at ``path`` when the export fails or is cancelled.
    """
    spec = _resolve(path, format)
    preset = preset if isinstance(preset, AxisPreset) else get_preset(preset)
    if spec.name == "vdb":
        available, reason = spec.status()
        if not available:
            from jetsolve.formats.vdb import VdbUnavailable

            raise VdbUnavailable(f"VDB is unavailable: {reason}")
    inner = None if progress is None else (lambda f: progress(SAMPLING_SHARE * f))
    velocity = sample_velocity(field, grid, progress=inner, should_stop=should_stop)
    points = probe_points(grid)
    analytic = float(np.abs(field.divergence(points)).max(initial=0.0))
    report = export_velocity(
        velocity,
        grid.bounds_min,
        grid.bounds_max,
        path,
        format=spec.name,
        preset=preset,
        normalize=normalize,
        vti_arrays=vti_arrays,
        vti_encoding=vti_encoding,
        analytic_max_abs_div=analytic,
        analytic_probe_points=len(points),
    )
    if progress is not None:
        progress(1.0)
    return report
