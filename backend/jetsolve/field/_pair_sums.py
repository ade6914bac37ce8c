"""Compiled (numba) pair sums for jet fields: a cell list, parallel over point tiles.

``JetField(backend="numba")`` evaluates through this module, and the compiled code of other
packages (the tracer, the matrix-free fit) takes its primitives from here.  The parts:

- ``_cells``: particles binned into cells of side radius_max / ``CELL_SUBDIVISION``, the
  table sorted so that a row of cells is one contiguous range; the cell rows within reach
  of a box of points; the truncation rule of ``jet_field`` (so the bound of
  ``kernel.truncation`` holds unchanged).
- ``_pair_loops``: one point's loop over a range of that table (u, and grad u if asked),
  the maths of ``jet_field`` regrouped; 2D is computed as 3D with z = 0.
- ``_point_sums``: :func:`evaluate` at scattered points, grouped in tiles that share one
  gathered candidate list.
- ``_grid_sums``: :func:`grid_velocity` on a tensor grid, the Gaussian factored into
  per-axis exponentials.
- ``_exp``: the hand-written exp(-y) the loops vectorise with (``EXP_REL_ERROR``).
- ``_threads``: :func:`kernel_threads` and the lock that keeps one caller in numba's pool.
"""

from __future__ import annotations

from jetsolve.field._cells import (
    CELL_SUBDIVISION,
    CELLS_PER_PARTICLE,
    MIN_CELL_LIMIT,
    ParticleBins,
    bin_particles,
    plane_groups,
)
from jetsolve.field._cells import _box_gap as _box_gap
from jetsolve.field._cells import _cell_span as _cell_span
from jetsolve.field._exp import _LOOP_MATH as _LOOP_MATH
from jetsolve.field._exp import EXP_REL_ERROR, exp_neg
from jetsolve.field._exp import _exp_neg as _exp_neg
from jetsolve.field._grid_sums import GRID_TILE, grid_velocity
from jetsolve.field._pair_loops import _run_mu_v as _run_mu_v
from jetsolve.field._pair_loops import _run_mu_vg as _run_mu_vg
from jetsolve.field._pair_loops import _run_p_v as _run_p_v
from jetsolve.field._pair_loops import _run_p_vg as _run_p_vg
from jetsolve.field._point_sums import (
    MAX_TILE_POINTS,
    MIN_TILE_POINTS,
    POINT_BLOCK,
    SMALL_TABLE,
    SMALL_TABLE_SHARE,
    TILE_SUBDIVISION,
    PairSums,
    evaluate,
    small_compact_table,
)
from jetsolve.field._threads import _CALL_LOCK as _CALL_LOCK
from jetsolve.field._threads import kernel_threads

__all__ = [
    "AVAILABLE",
    "EXP_REL_ERROR",
    "CELL_SUBDIVISION",
    "CELLS_PER_PARTICLE",
    "MIN_CELL_LIMIT",
    "POINT_BLOCK",
    "TILE_SUBDIVISION",
    "MIN_TILE_POINTS",
    "MAX_TILE_POINTS",
    "SMALL_TABLE",
    "SMALL_TABLE_SHARE",
    "GRID_TILE",
    "kernel_threads",
    "PairSums",
    "ParticleBins",
    "bin_particles",
    "evaluate",
    "grid_velocity",
    "plane_groups",
    "exp_neg",
    "small_compact_table",
]

#: Always True (numba is a hard dependency); kept while code outside the field package reads it.
AVAILABLE = True
