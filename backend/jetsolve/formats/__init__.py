"""Field files read and written: NPZ, Unreal FGA, Unity VF, OpenVDB, VTK VTI, point lists,
polylines, particle tables and the compact particle file.

numpy only (OpenVDB runs in the system Python, see ``vdb``).  Writers take an
``grid.ExportGrid`` in host axes (``axes``: the presets of the host applications); readers
return a ``grid.ImportedField``; ``registry`` names every format and reads any field file.
Sampling a field and tracing streamlines happen before these modules, in ``jetsolve.export``.
"""
