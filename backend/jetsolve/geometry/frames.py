"""Orthonormal frames along curves: 2D (T, N), 3D Frenet with a Bishop fallback, 3D Bishop.

Every frame is returned as a rotation matrix ``R`` of shape (d, d) whose COLUMNS are the
frame vectors: ``R = [T N]`` in 2D and ``R = [T N B]`` in 3D, with ``B = T x N``, so
``R^T R = I`` and ``det R = +1``.  A template ``G`` given in the local frame is placed in
world coordinates as ``R G R^T`` (``templates.place_in_frames``).

Notes
-----
2D: ``N`` is ``T`` rotated by +90 degrees (counter-clockwise), ``N = (-T_y, T_x)``; there
is no mode to choose.

3D, ``"bishop"``: a rotation-minimising (parallel-transport) frame computed with the
double-reflection method (Wang, Juettler, Zheng and Liu, "Computation of rotation
minimizing frames", ACM TOG 2008).  Between consecutive samples (x_k, t_k) and
(x_{k+1}, t_{k+1}) a vector is reflected in the plane normal to v1 = x_{k+1} - x_k and
then in the plane normal to v2 = t_{k+1} - t_L (t_L the reflected tangent); the composed
map is orthogonal with determinant +1.  The frame does not twist about T: dN/ds . B = 0.

3D, ``"frenet"``: the principal normal ``N = kappa_vec / |kappa_vec|`` with
``kappa_vec = (r'' - (r''.T) T) / |r'|^2`` wherever the curvature |kappa_vec| times the
curve length is at least ``curvature_tol``; elsewhere (straight segments, inflection
points) the previous frame is carried on by parallel transport.  The sign of N is kept
continuous: it equals the principal normal at the first curved sample and afterwards is
chosen to agree with the transported previous frame, so the frame does not flip at an
inflection of a plane curve (after it, N points away from the centre of curvature).  Where
a straight stretch separates arcs with different osculating planes the Frenet frame jumps
by the angle between the planes; the Bishop frame never jumps.

Before the first curved sample, and for the Bishop frame throughout, the frame is the
parallel transport of the Frenet frame at the first curved sample.  A curve with no
curvature anywhere (a polyline, a line) starts from the normal of its first bend of the
tangent, or for a straight line from the world axis least aligned with T, made
perpendicular to T.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "FRAME_MODES",
    "DEFAULT_CURVATURE_TOL",
    "frames_2d",
    "rotation_minimising_frames",
    "frenet_frames",
    "curve_frames",
]

FRAME_MODES = ("frenet", "bishop")
#: Default threshold on (curvature * curve length) below which "frenet" falls back to transport.
DEFAULT_CURVATURE_TOL = 1e-6
# Frame samples per curve piece for ``curve_frames`` (transport accuracy is O(h^4) per length).
_SAMPLES_PER_PIECE = 32
# Steps shorter than this (relative to the length) mirror in t_k + t_{k+1}, not the chord.
_SHORT_STEP = 1e-7


def _check_vectors(name: str, arr, dim: int | None = None) -> np.ndarray:
    arr = np.asarray(arr, dtype=float)
    if arr.ndim != 2 or (dim is not None and arr.shape[1] != dim):
        want = f"(n, {dim})" if dim is not None else "(n, d)"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def _unit_rows(name: str, arr: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(arr, axis=1)
    if np.any(norm == 0):
        raise ValueError(f"{name} has a zero vector at index {int(np.argmax(norm == 0))}")
    return arr / norm[:, None]


def _assemble(tangents: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """R with columns T, N, T x N: shape (n, 3, 3)."""
    return np.stack([tangents, normals, np.cross(tangents, normals)], axis=2)


def _perpendicular(t: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to unit t: the least-aligned world axis, orthogonalised."""
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(t)))] = 1.0
    n = axis - (axis @ t) * t
    return n / np.linalg.norm(n)


def _transport_maps(points: np.ndarray, tangents: np.ndarray, scale: float) -> np.ndarray:
    """Double-reflection maps M_k taking frame k to frame k+1: shape (n-1, 3, 3), orthogonal.

    For steps shorter than ``_SHORT_STEP * scale`` the chord's direction is dominated by
    rounding, and the first mirror uses t_k + t_{k+1} instead (equal to the chord direction
    up to O(h^2)).
    """
    eye = np.eye(3)
    v1 = np.diff(points, axis=0)
    short = np.linalg.norm(v1, axis=1) < _SHORT_STEP * scale
    v1[short] = tangents[:-1][short] + tangents[1:][short]
    c1 = np.einsum("ki,ki->k", v1, v1)
    degenerate = c1 <= 1e-30
    c1 = np.where(degenerate, 1.0, c1)
    h1 = eye - 2.0 * np.einsum("ki,kj->kij", v1, v1) / c1[:, None, None]
    h1[degenerate] = eye
    t_left = np.einsum("kij,kj->ki", h1, tangents[:-1])
    v2 = tangents[1:] - t_left
    c2 = np.einsum("ki,ki->k", v2, v2)
    still = c2 <= 1e-30
    c2 = np.where(still, 1.0, c2)
    h2 = eye - 2.0 * np.einsum("ki,kj->kij", v2, v2) / c2[:, None, None]
    h2[still] = eye
    return np.einsum("kij,kjl->kil", h2, h1)


def _orthonormal_to(vec, t):
    """Python-float helper: vec made perpendicular to unit t and normalised (3-lists)."""
    dot = vec[0] * t[0] + vec[1] * t[1] + vec[2] * t[2]
    x, y, z = vec[0] - dot * t[0], vec[1] - dot * t[1], vec[2] - dot * t[2]
    norm = (x * x + y * y + z * z) ** 0.5
    return [x / norm, y / norm, z / norm]


def _propagate(maps, tangents, kappa_dir, valid, anchor, start_normal, snap):
    """Carry the normal from ``anchor`` backwards by transport and forwards by transport,
    snapping to +-kappa_dir where ``valid`` if ``snap``. Returns normals (n, 3)."""
    n = tangents.shape[0]
    M = maps.tolist()
    T = tangents.tolist()
    K = kappa_dir.tolist()
    ok = valid.tolist()
    normals = [None] * n
    normals[anchor] = list(start_normal)
    for k in range(anchor - 1, -1, -1):
        m, r = M[k], normals[k + 1]  # inverse of the orthogonal map is its transpose
        vec = [m[0][i] * r[0] + m[1][i] * r[1] + m[2][i] * r[2] for i in range(3)]
        normals[k] = _orthonormal_to(vec, T[k])
    for k in range(anchor + 1, n):
        m, r = M[k - 1], normals[k - 1]
        vec = [m[i][0] * r[0] + m[i][1] * r[1] + m[i][2] * r[2] for i in range(3)]
        if snap and ok[k]:
            kd = K[k]
            sign = 1.0 if kd[0] * vec[0] + kd[1] * vec[1] + kd[2] * vec[2] >= 0.0 else -1.0
            vec = [sign * kd[0], sign * kd[1], sign * kd[2]]
        normals[k] = _orthonormal_to(vec, T[k])
    return np.array(normals)


def frames_2d(tangents) -> np.ndarray:
    """2D frames ``R = [T N]`` with ``N = T`` rotated +90 degrees.

    Parameters
    ----------
    tangents : array_like, shape (n, 2)
        Tangent directions (need not be unit length, must be non-zero).

    Returns
    -------
    ndarray, shape (n, 2, 2)
        ``R[:, :, 0] = T``, ``R[:, :, 1] = N = (-T_y, T_x)``; det R = +1.
    """
    t = _unit_rows("tangents", _check_vectors("tangents", tangents, 2))
    normals = np.stack([-t[:, 1], t[:, 0]], axis=1)
    return np.stack([t, normals], axis=2)


def rotation_minimising_frames(points, tangents, initial_normal) -> np.ndarray:
    """Bishop (rotation-minimising) frames by double reflection.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Ordered samples of a curve, dense enough to resolve its turning.
    tangents : array_like, shape (n, 3)
        Tangents at the samples (normalised here).
    initial_normal : array_like, shape (3,)
        Normal at sample 0; its component along the first tangent is removed.

    Returns
    -------
    ndarray, shape (n, 3, 3)
        Frames ``[T N B]`` (columns).
    """
    x = _check_vectors("points", points, 3)
    t = _unit_rows("tangents", _check_vectors("tangents", tangents, 3))
    if t.shape != x.shape:
        raise ValueError(f"tangents must have the shape of points {x.shape}, got {t.shape}")
    n0 = np.asarray(initial_normal, dtype=float)
    if n0.shape != (3,) or not np.all(np.isfinite(n0)):
        raise ValueError(f"initial_normal must be a finite 3-vector, got {initial_normal!r}")
    n0 = n0 - (n0 @ t[0]) * t[0]
    if np.linalg.norm(n0) <= 1e-12 * max(1.0, np.linalg.norm(initial_normal)):
        raise ValueError("initial_normal must not be parallel to the first tangent")
    scale = float(np.ptp(x, axis=0).max()) or 1.0
    maps = _transport_maps(x, t, scale)
    normals = _propagate(maps, t, t, np.zeros(len(t), bool), 0, n0 / np.linalg.norm(n0), False)
    return _assemble(t, normals)


def frenet_frames(
    points,
    first,
    second,
    mode: str = "frenet",
    length: float | None = None,
    curvature_tol: float = DEFAULT_CURVATURE_TOL,
) -> np.ndarray:
    """3D frames along ordered, dense samples of a curve (module Notes).

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Ordered samples, dense enough for parallel transport to be accurate.
    first, second : array_like, shape (n, 3)
        First and second derivatives r'(t), r''(t) at the samples (any parameter t).
    mode : {"frenet", "bishop"}
        Frenet with transport fallback, or pure rotation-minimising.
    length : float, optional
        Curve length that makes ``curvature_tol`` dimensionless; default the length of the
        polyline through ``points``.
    curvature_tol : float
        Frenet is used where curvature * length >= curvature_tol.

    Returns
    -------
    ndarray, shape (n, 3, 3)
        Frames ``[T N B]`` (columns), orthonormal with det +1.
    """
    if mode not in FRAME_MODES:
        raise ValueError(f"mode must be one of {FRAME_MODES}, got {mode!r}")
    x = _check_vectors("points", points, 3)
    d1 = _check_vectors("first", first, 3)
    d2 = _check_vectors("second", second, 3)
    if d1.shape != x.shape or d2.shape != x.shape:
        raise ValueError(f"first and second must have the shape of points {x.shape}")
    if not (np.isfinite(curvature_tol) and curvature_tol > 0):
        raise ValueError(f"curvature_tol must be > 0, got {curvature_tol!r}")
    speed = np.linalg.norm(d1, axis=1)
    if np.any(speed == 0):
        raise ValueError(f"first has a zero derivative at sample {int(np.argmax(speed == 0))}")
    t = d1 / speed[:, None]
    if length is None:
        length = float(np.linalg.norm(np.diff(x, axis=0), axis=1).sum())
    if not (np.isfinite(length) and length > 0):
        raise ValueError(f"length must be > 0, got {length!r}")

    kappa = (d2 - np.einsum("ki,ki->k", d2, t)[:, None] * t) / (speed**2)[:, None]
    kappa_norm = np.linalg.norm(kappa, axis=1)
    valid = kappa_norm * length >= curvature_tol
    kappa_dir = np.where(valid[:, None], kappa / np.where(valid, kappa_norm, 1.0)[:, None], 0.0)

    if np.any(valid):
        anchor = int(np.argmax(valid))
        start = kappa_dir[anchor]
    else:
        anchor = 0
        bend = np.linalg.norm(t - (t @ t[0])[:, None] * t[0], axis=1)
        turning = bend > 1e-8
        if np.any(turning):
            k = int(np.argmax(turning))
            start = (t[k] - (t[k] @ t[0]) * t[0]) / bend[k]
        else:
            start = _perpendicular(t[0])
    maps = _transport_maps(x, t, length)
    normals = _propagate(maps, t, kappa_dir, valid, anchor, start, mode == "frenet")
    return _assemble(t, normals)


def curve_frames(
    curve, t, mode: str = "frenet", curvature_tol: float = DEFAULT_CURVATURE_TOL
) -> np.ndarray:
    """Frames of a curve at parameters t, independent of how sparse t is.

    In 3D the transport runs over the union of t and a dense grid of
    ``32 * curve.n_pieces + 1`` parameters, so sparse samples get the same frames as
    dense ones.

    Parameters
    ----------
    curve : jetsolve.geometry.curves.Curve
        Any curve (uses ``dim``, ``n_pieces``, ``position``, ``derivative``,
        ``second_derivative`` and ``arc_length``).
    t : array_like, shape (n,)
        Parameters in [0, 1].
    mode : {"frenet", "bishop"}
        Ignored in 2D, where the frame is (T, N).
    curvature_tol : float
        See :func:`frenet_frames`.

    Returns
    -------
    ndarray, shape (n, d, d)
    """
    if mode not in FRAME_MODES:
        raise ValueError(f"mode must be one of {FRAME_MODES}, got {mode!r}")
    t = np.atleast_1d(np.asarray(t, dtype=float))
    if t.ndim != 1 or not np.all(np.isfinite(t)) or np.any(t < 0) or np.any(t > 1):
        raise ValueError("t must be a 1-D array of parameters in [0, 1]")
    if curve.dim == 2:
        return frames_2d(curve.derivative(t))
    dense = np.linspace(0.0, 1.0, _SAMPLES_PER_PIECE * curve.n_pieces + 1)
    grid, inverse = np.unique(np.concatenate([t, dense]), return_inverse=True)
    frames = frenet_frames(
        curve.position(grid),
        curve.derivative(grid),
        curve.second_derivative(grid),
        mode=mode,
        length=curve.arc_length,
        curvature_tol=curvature_tol,
    )
    return frames[inverse[: t.size]]
