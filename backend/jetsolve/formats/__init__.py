"""Field export and import: NPZ, Unreal FGA, Unity VF, OpenVDB, VTK VTI, point lists, polylines.

numpy only (OpenVDB runs in the system Python, see :mod:`.vdb`).  Writers take
an :class:`ExportGrid` in host axes; readers return an :class:`ImportedField`.
Sampling a field and tracing streamlines happen before these modules, in
:mod:`jetsolve.export`.
"""

from jetsolve.formats.axes import PRESETS, AxisPreset, get_preset, map_grid, unmap_grid
from jetsolve.formats.divergence import divergence, divergence_stats, vorticity
from jetsolve.formats.grid import ExportGrid, ImportedField, slice_2d_as_3d
from jetsolve.formats.registry import (
    FORMATS,
    GRID_FORMATS,
    FormatSpec,
    format_for_path,
    get_format,
    read_field,
)
from jetsolve.formats.vdb import VdbStatus, VdbUnavailable, vdb_status

__all__ = [
    "FORMATS",
    "GRID_FORMATS",
    "PRESETS",
    "AxisPreset",
    "ExportGrid",
    "FormatSpec",
    "ImportedField",
    "VdbStatus",
    "VdbUnavailable",
    "divergence",
    "divergence_stats",
    "format_for_path",
    "get_format",
    "get_preset",
    "map_grid",
    "read_field",
    "slice_2d_as_3d",
    "unmap_grid",
    "vdb_status",
    "vorticity",
]
