"""Field export and import: NPZ, Unreal FGA, Unity VF, OpenVDB, VTK VTI, point lists, polylines.

numpy only (OpenVDB runs in the system Python, see :mod:`.vdb`).  Writers take
an :class:`ExportGrid` in host axes; readers return an :class:`ImportedField`;
:func:`export_field` does the whole path from a field to a file with a report.
"""

from .axes import PRESETS, AxisPreset, get_preset, map_grid, unmap_grid
from .divergence import divergence, divergence_stats, vorticity
from .export import VTI_ARRAYS, ExportReport, export_field, export_velocity
from .grid import ExportGrid, ImportedField, slice_2d_as_3d
from .registry import FORMATS, GRID_FORMATS, FormatSpec, format_for_path, get_format, read_field
from .vdb import VdbStatus, VdbUnavailable, vdb_status

__all__ = [
    "FORMATS",
    "GRID_FORMATS",
    "PRESETS",
    "VTI_ARRAYS",
    "AxisPreset",
    "ExportGrid",
    "ExportReport",
    "FormatSpec",
    "ImportedField",
    "VdbStatus",
    "VdbUnavailable",
    "divergence",
    "divergence_stats",
    "export_field",
    "export_velocity",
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
