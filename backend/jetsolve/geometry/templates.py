"""Gradient templates: named trace-free matrices for the target VELOCITY GRADIENT.

A template ``G`` is a velocity gradient in a local frame, ``G[i][l] = du_i/dx_l`` in
local coordinates (index order of the conventions page).  Users design gradients (spin,
stretch, shear rates); the solver then finds the mu that produces them.  Templates are
NOT values of mu: an isolated 1-jet's gradient is not -mu (conventions page).

Placed on a frame ``R`` whose columns are the local axes (``R = [T N]`` in 2D,
``[T N B]`` in 3D, see ``frames.py``), the world-frame gradient is ``R G R^T``: with local
coordinates xi = R^T x and local velocity v = R^T u, dv/dxi = R^T (du/dx) R = G.

2D templates (``TEMPLATES_2D``), local axes (T, N):

- ``"spin"``    = [[0, -1], [1, 0]]: u = (-y, x), counter-clockwise rotation at rate 1;
- ``"stretch"`` = [[1, 0], [0, -1]]: stretch along T, compress along N;
- ``"shear"``   = [[0, 1], [0, 0]]:  u_T = y, the T-velocity grows with the N coordinate.

3D templates (``TEMPLATES_3D``), local axes (x, y, z) = (T, N, B), exactly as printed in
thesis Table 4.1:

- scale ``"Sxy"`` = diag(1, -1, 0), ``"Sxz"`` = diag(1, 0, -1), ``"Syz"`` = diag(0, 1, -1);
- rotation ``"Rx"`` = [[0,0,0],[0,0,-1],[0,1,0]] (u = e_x cross x: counter-clockwise about
  +x, i.e. about T), ``"Rz"`` = [[0,-1,0],[1,0,0],[0,0,0]] (counter-clockwise about +z = B),
  ``"Ry"`` = [[0,0,-1],[0,0,0],[1,0,0]] (u = (-z, 0, x): note the thesis's sign makes this
  a rotation about -y, i.e. clockwise about N);
- shear ``"Sh1"`` (entry [0][1] = 1: u_x = y), ``"Sh2"`` ([1][2] = 1: u_y = z),
  ``"Sh3"`` ([0][2] = 1: u_x = z).

A twist of the flow about a curve is therefore ``"Rx"`` (rotation about the tangent) in
this module's frame convention (the thesis's Fig. 6.9 uses ``R_y`` with its own axes).
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable, Mapping
from types import MappingProxyType

import numpy as np

__all__ = [
    "TEMPLATES_2D",
    "TEMPLATES_3D",
    "TEMPLATES",
    "template",
    "combine_templates",
    "place_in_frames",
]


def _frozen(rows) -> np.ndarray:
    arr = np.array(rows, dtype=float)
    arr.setflags(write=False)
    return arr


#: 2D templates by name (module docstring), read-only (2, 2) arrays.
TEMPLATES_2D = MappingProxyType(
    {
        "spin": _frozen([[0, -1], [1, 0]]),
        "stretch": _frozen([[1, 0], [0, -1]]),
        "shear": _frozen([[0, 1], [0, 0]]),
    }
)

#: 3D templates of thesis Table 4.1 by name, read-only (3, 3) arrays.
TEMPLATES_3D = MappingProxyType(
    {
        "Sxy": _frozen([[1, 0, 0], [0, -1, 0], [0, 0, 0]]),
        "Sxz": _frozen([[1, 0, 0], [0, 0, 0], [0, 0, -1]]),
        "Syz": _frozen([[0, 0, 0], [0, 1, 0], [0, 0, -1]]),
        "Rx": _frozen([[0, 0, 0], [0, 0, -1], [0, 1, 0]]),
        "Ry": _frozen([[0, 0, -1], [0, 0, 0], [1, 0, 0]]),
        "Rz": _frozen([[0, -1, 0], [1, 0, 0], [0, 0, 0]]),
        "Sh1": _frozen([[0, 1, 0], [0, 0, 0], [0, 0, 0]]),
        "Sh2": _frozen([[0, 0, 0], [0, 0, 1], [0, 0, 0]]),
        "Sh3": _frozen([[0, 0, 1], [0, 0, 0], [0, 0, 0]]),
    }
)

#: Templates by dimension.
TEMPLATES = MappingProxyType({2: TEMPLATES_2D, 3: TEMPLATES_3D})


def _check_dim(dim) -> int:
    if dim not in (2, 3) or isinstance(dim, bool):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    return int(dim)


def template(name: str, dim: int) -> np.ndarray:
    """A copy of the named template.

    Parameters
    ----------
    name : str
        A key of ``TEMPLATES[dim]``.
    dim : {2, 3}

    Returns
    -------
    ndarray, shape (dim, dim)
    """
    table = TEMPLATES[_check_dim(dim)]
    if name not in table:
        raise ValueError(f"name {name!r} is not a {dim}D template; choose from {', '.join(table)}")
    return np.array(table[name])


def combine_templates(terms, dim: int, matrix=None) -> np.ndarray:
    """Weighted sum of named templates plus an optional raw matrix, in the local frame.

    Parameters
    ----------
    terms : mapping of str to float, or iterable of (name, weight) pairs
        Template names (``TEMPLATES[dim]``) and finite weights; may be empty.
    dim : {2, 3}
    matrix : array_like, shape (dim, dim), optional
        Finite raw matrix added to the sum (not made trace-free here).

    Returns
    -------
    ndarray, shape (dim, dim)
        ``sum_k weight_k TEMPLATES[dim][name_k] (+ matrix)``.
    """
    dim = _check_dim(dim)
    pairs = terms.items() if isinstance(terms, Mapping) else terms
    if not isinstance(pairs, Iterable):
        raise ValueError(
            f"terms must be a mapping or a list of (name, weight) pairs, got {terms!r}"
        )
    total = np.zeros((dim, dim))
    for k, pair in enumerate(pairs):
        try:
            name, weight = pair
        except (TypeError, ValueError):
            raise ValueError(f"terms[{k}] must be a (name, weight) pair, got {pair!r}") from None
        if (
            isinstance(weight, bool)
            or not isinstance(weight, numbers.Real)
            or not np.isfinite(weight)
        ):
            raise ValueError(f"terms[{k}] weight must be a finite number, got {weight!r}")
        if not isinstance(name, str):
            raise ValueError(f"terms[{k}] name must be a string, got {name!r}")
        try:
            total += float(weight) * template(name, dim)
        except ValueError as exc:
            raise ValueError(f"terms[{k}]: {exc}") from None
    if matrix is not None:
        raw = np.asarray(matrix, dtype=float)
        if raw.shape != (dim, dim) or not np.all(np.isfinite(raw)):
            raise ValueError(f"matrix must be a finite {dim} x {dim} matrix, got {matrix!r}")
        total += raw
    return total


def place_in_frames(local, frames) -> np.ndarray:
    """World-frame gradients ``R G R^T`` of a local template on each frame.

    Parameters
    ----------
    local : array_like, shape (d, d)
        Template G in the local frame.
    frames : array_like, shape (n, d, d)
        Rotations whose columns are the local axes.

    Returns
    -------
    ndarray, shape (n, d, d)
    """
    g = np.asarray(local, dtype=float)
    r = np.asarray(frames, dtype=float)
    if g.ndim != 2 or g.shape[0] != g.shape[1] or g.shape[0] not in (2, 3):
        raise ValueError(f"local must be a 2 x 2 or 3 x 3 matrix, got shape {g.shape}")
    if r.ndim != 3 or r.shape[1:] != g.shape:
        raise ValueError(f"frames must have shape (n, {g.shape[0]}, {g.shape[0]}), got {r.shape}")
    return np.einsum("nij,jk,nlk->nil", r, g, r)
