"""Formats by name and file extension: what each writes, reads and needs."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from jetsolve.formats.fga import MAX_SIZE as FGA_MAX_SIZE
from jetsolve.formats.fga import read_fga, write_fga
from jetsolve.formats.grid import ImportedField
from jetsolve.formats.npz import read_npz, write_npz
from jetsolve.formats.vdb import read_vdb, vdb_status, write_vdb
from jetsolve.formats.vf import MAX_SIZE as VF_MAX_SIZE
from jetsolve.formats.vf import read_vf, write_vf
from jetsolve.formats.vti import read_vti, write_vti

__all__ = ["FormatSpec", "FORMATS", "GRID_FORMATS", "get_format", "format_for_path", "read_field"]


@dataclass(frozen=True)
class FormatSpec:
    """One file format.

    ``kind`` is "grid" (a sampled velocity field), "particles" or "lines";
    ``needs_3d`` formats take a 2D scene as one Z slice; ``max_size`` is the
    most samples per axis the target host accepts (None: no limit).
    """

    name: str
    extension: str
    kind: str
    label: str
    media_type: str
    needs_3d: bool = False
    max_size: int | None = None
    writer: Callable | None = None
    reader: Callable | None = None
    notes: str = ""

    def status(self) -> tuple[bool, str]:
        """(available, reason): only VDB depends on the machine."""
        if self.name == "vdb":
            s = vdb_status()
            return s.available, s.reason
        return True, ""


#: Every format, keyed by name (= extension without the dot).
FORMATS = {
    f.name: f
    for f in (
        FormatSpec(
            "npz",
            ".npz",
            "grid",
            "NumPy archive",
            "application/octet-stream",
            writer=write_npz,
            reader=read_npz,
            notes=(
                "velocity (NX, NY[, NZ], d) float32 in 'ij' order, bounds, sampling, up_axis, "
                "handedness, units"
            ),
        ),
        FormatSpec(
            "fga",
            ".fga",
            "grid",
            "Unreal vector field (FGA)",
            "text/plain",
            needs_3d=True,
            max_size=FGA_MAX_SIZE,
            writer=write_fga,
            reader=read_fga,
            notes="Unreal accepts at most 128 per axis and stores half floats",
        ),
        FormatSpec(
            "vf",
            ".vf",
            "grid",
            "Unity VFX Graph vector field (VF)",
            "application/octet-stream",
            needs_3d=True,
            max_size=VF_MAX_SIZE,
            writer=write_vf,
            reader=read_vf,
            notes=(
                "set the VFX Graph block's encoding to 'Signed' for float data; VF stores no bounds"
            ),
        ),
        FormatSpec(
            "vdb",
            ".vdb",
            "grid",
            "OpenVDB (Houdini, Blender)",
            "application/octet-stream",
            needs_3d=True,
            writer=write_vdb,
            reader=read_vdb,
            notes="Vec3SGrid, class unknown, contravariant-relative, background 0",
        ),
        FormatSpec(
            "vti",
            ".vti",
            "grid",
            "VTK ImageData (ParaView)",
            "application/xml",
            writer=write_vti,
            reader=read_vti,
            notes="point data 'velocity' Float32 x3, optional speed, vorticity, divergence",
        ),
        FormatSpec(
            "csv",
            ".csv",
            "particles",
            "Particle point list (CSV)",
            "text/csv",
            notes="x, y, z, px, py, pz, mu_00..mu_22, sigma",
        ),
        FormatSpec(
            "json",
            ".json",
            "particles",
            "Particle point list (JSON)",
            "application/json",
            notes="{dim, particles: [{position, momentum, mu, sigma}]}",
        ),
        FormatSpec(
            "obj",
            ".obj",
            "lines",
            "Streamlines (OBJ polylines)",
            "text/plain",
            notes="v and l records",
        ),
        FormatSpec(
            "ply",
            ".ply",
            "lines",
            "Streamlines (PLY)",
            "text/plain",
            notes="vertices with speed, edges",
        ),
    )
}

GRID_FORMATS = tuple(name for name, f in FORMATS.items() if f.kind == "grid")


def get_format(name: str) -> FormatSpec:
    """The format called ``name``; ValueError listing the known ones otherwise."""
    try:
        return FORMATS[str(name).lower().lstrip(".")]
    except KeyError:
        raise ValueError(f"format must be one of {sorted(FORMATS)}, got {name!r}") from None


def format_for_path(path, kind: str | None = None) -> FormatSpec:
    """The format of a file name, by extension; ``kind`` restricts the choice."""
    suffix = Path(path).suffix.lower()
    candidates = [
        f for f in FORMATS.values() if f.extension == suffix and (kind is None or f.kind == kind)
    ]
    if not candidates:
        known = sorted(f.extension for f in FORMATS.values() if kind is None or f.kind == kind)
        raise ValueError(
            f"unsupported file type {suffix or '(none)'!r} for {str(path)!r}: use one of "
            f"{', '.join(known)}"
        )
    return candidates[0]


def read_field(path, format: str | None = None, **options) -> ImportedField:
    """Read a velocity grid from any grid format (chosen by extension unless given).

    Options go to the format's reader: ``axis_order`` (npz), ``name`` (vti, vdb),
    ``bounds_min`` / ``bounds_max`` (vf, which stores none).
    """
    spec = get_format(format) if format is not None else format_for_path(path, kind="grid")
    if spec.reader is None:
        raise ValueError(f"format {spec.name!r} cannot be read as a velocity grid")
    return spec.reader(path, **options)
