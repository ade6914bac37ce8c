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
    CELLS_PER_PARTICLE,
    MIN_CELL_LIMIT,
    ParticleBins,
    _box_gap,
    _cell_span,
    bin_particles,
    plane_groups,
)
from jetsolve.field._exp import _LOOP_MATH, EXP_REL_ERROR, _exp_neg, exp_neg
from jetsolve.field._grid_sums import grid_velocity
from jetsolve.field._pair_loops import _run_mu_v, _run_mu_vg, _run_p_v, _run_p_vg
from jetsolve.field._point_sums import MIN_TILE_POINTS, PairSums, evaluate, small_compact_table
from jetsolve.field._threads import _CALL_LOCK, kernel_threads

__all__ = [
    "CELLS_PER_PARTICLE",
    "EXP_REL_ERROR",
    "MIN_CELL_LIMIT",
    "MIN_TILE_POINTS",
    "PairSums",
    "ParticleBins",
    "bin_particles",
    "evaluate",
    "exp_neg",
    "grid_velocity",
    "kernel_threads",
    "plane_groups",
    "small_compact_table",
    # compiled primitives the compiled code of other packages (trace, fit) builds on
    "_CALL_LOCK",
    "_LOOP_MATH",
    "_box_gap",
    "_cell_span",
    "_exp_neg",
    "_run_mu_v",
    "_run_mu_vg",
    "_run_p_v",
    "_run_p_vg",
]
