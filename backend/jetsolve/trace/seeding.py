"""Where streamlines start: seed generators and a seed budget.

Seeds on a jittered grid filling a box, on a patch of a plane, on rings around particles, along
curves; :func:`budget` keeps the most important groups within a number of seeds.  The evenly
spaced 2D lines choose their own seeds as they go (``evenly_spaced.py``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "grid_seeds_3d",
    "plane_seeds",
    "particle_ring_seeds",
    "curve_seeds",
    "budget",
    "check_count",
    "random_generator",
]


def random_generator(seed) -> np.random.Generator:
    """``seed`` (an int, a numpy Generator or None) as a Generator, or ValueError."""
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is None or (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool)):
        return np.random.default_rng(seed)
    raise ValueError(f"seed must be an int, a numpy Generator or None, got {seed!r}")


def check_count(name, value, minimum=1) -> int:
    """``value`` as an int >= ``minimum``, or a ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _check_box(bounds_min, bounds_max):
    lo = np.asarray(bounds_min, dtype=float)
    hi = np.asarray(bounds_max, dtype=float)
    if lo.ndim != 1 or lo.shape != hi.shape or lo.shape[0] not in (2, 3):
        raise ValueError(
            f"bounds_min and bounds_max must both have length 2 or 3, got {lo.shape} and {hi.shape}"
        )
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo < hi)):
        raise ValueError(
            f"bounds_min must be < bounds_max (finite), got {tuple(lo)} and {tuple(hi)}"
        )
    return lo, hi


def _unit(v, name):
    v = np.asarray(v, dtype=float)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    if np.any(n == 0) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be finite and non-zero")
    return v / n


def _plane_basis(normals):
    """Orthonormal (e1, e2), each (n, 3), perpendicular to unit normals (n, 3)."""
    axis = np.eye(3)[np.argmin(np.abs(normals), axis=1)]
    e1 = np.cross(normals, axis)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(normals, e1)
    return e1, e2


def _grid_shape(extent, count):
    """Cells per axis (product <= count), close to cubic cells."""
    d = extent.shape[0]
    cell = (float(np.prod(extent)) / count) ** (1.0 / d)
    while True:
        n = np.maximum(1, np.floor(extent / cell + 1e-9)).astype(int)
        if int(np.prod(n)) <= count:
            return n
        cell *= 1.05


def grid_seeds_3d(bounds_min, bounds_max, count: int, seed=0, jitter: float = 1.0) -> np.ndarray:
    """Seeds on a jittered regular grid filling a box.

    Parameters
    ----------
    bounds_min, bounds_max : array_like, shape (d,)
        Corners of the box (d = 3, or 2).
    count : int
        Largest number of seeds; the grid has cells as close to cubes as fits.
    seed : int, numpy Generator or None
    jitter : float
        In [0, 1]: 0 puts each seed at its cell centre, 1 anywhere in its cell.

    Returns
    -------
    ndarray, shape (k, d)
        ``k <= count``, in grid order (first axis slowest).
    """
    lo, hi = _check_box(bounds_min, bounds_max)
    count = check_count("count", count)
    if not 0.0 <= float(jitter) <= 1.0:
        raise ValueError(f"jitter must be in [0, 1], got {jitter!r}")
    rng = random_generator(seed)
    extent = hi - lo
    n = _grid_shape(extent, count)
    cell = extent / n
    idx = np.stack(np.meshgrid(*[np.arange(k) for k in n], indexing="ij"), axis=-1).reshape(
        -1, lo.shape[0]
    )
    offset = 0.5 + float(jitter) * (rng.random(idx.shape) - 0.5)
    return lo + (idx + offset) * cell


def plane_seeds(origin, normal, extent, count: int, seed=0, jitter: float = 0.0) -> np.ndarray:
    """Seeds on a rectangular patch of a plane (a slice through a 3D field).

    Parameters
    ----------
    origin : array_like, shape (3,)
        Centre of the patch.
    normal : array_like, shape (3,)
        Normal of the plane (any length > 0).
    extent : float or array_like, shape (2,)
        Side lengths of the patch along its two in-plane axes.
    count : int
        Largest number of seeds.
    seed : int, numpy Generator or None
    jitter : float
        In [0, 1], as in :func:`grid_seeds_3d`.

    Returns
    -------
    ndarray, shape (k, 3)
        ``k <= count`` seeds, all on the plane.

    Notes
    -----
    The in-plane axes are ``e1 = normal x a / |normal x a|`` with ``a`` the
    coordinate axis least aligned with the normal, and ``e2 = normal x e1``.
    """
    o = np.asarray(origin, dtype=float)
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise ValueError(f"origin must be a finite point of shape (3,), got {np.shape(origin)}")
    nrm = np.asarray(normal, dtype=float)
    if nrm.shape != (3,):
        raise ValueError(f"normal must have shape (3,), got {nrm.shape}")
    nrm = _unit(nrm, "normal")
    ext = np.broadcast_to(np.asarray(extent, dtype=float), (2,))
    if not (np.all(np.isfinite(ext)) and np.all(ext > 0)):
        raise ValueError(f"extent must be > 0, got {extent!r}")
    flat = grid_seeds_3d(-0.5 * ext, 0.5 * ext, count, seed, jitter)
    e1, e2 = _plane_basis(nrm[None, :])
    return o + flat[:, :1] * e1 + flat[:, 1:] * e2


def _fibonacci_sphere(count):
    """count unit vectors spread evenly over the sphere, shape (count, 3)."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    phi = i * math.pi * (3.0 - math.sqrt(5.0))
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def particle_ring_seeds(
    positions, radii, per_ring: int, normals=None, phase: float = 0.0
) -> np.ndarray:
    """Rings of seeds around particles, so lines pass close to every feature.

    Parameters
    ----------
    positions : array_like, shape (n, d)
        Particle positions (d = 2 or 3).
    radii : float or array_like, shape (n,)
        Ring radius per particle (about its sigma).
    per_ring : int
        Seeds per particle.
    normals : array_like, shape (n, 3), optional
        3D only: each ring lies in the plane through the particle perpendicular
        to its normal (e.g. the momentum, or the spin axis of a 1-jet); rows
        of zeros, or None, put the seeds on the sphere of that radius instead
        (a Fibonacci lattice).
    phase : float
        Angle (radians) of the first seed on each ring.

    Returns
    -------
    ndarray, shape (n * per_ring, d)
        Particle-major: seeds ``per_ring * b`` to ``per_ring * (b + 1) - 1``
        belong to particle b.
    """
    q = np.asarray(positions, dtype=float)
    if q.ndim != 2 or q.shape[1] not in (2, 3):
        raise ValueError(f"positions must have shape (n, 2) or (n, 3), got {q.shape}")
    n, d = q.shape
    r = np.asarray(radii, dtype=float)
    try:
        r = np.broadcast_to(r, (n,))
    except ValueError:
        raise ValueError(f"radii must be a number or have shape ({n},), got {r.shape}") from None
    if not (np.all(np.isfinite(r)) and np.all(r > 0)):
        raise ValueError("radii must be finite and > 0")
    per_ring = check_count("per_ring", per_ring)
    angles = float(phase) + 2.0 * math.pi * np.arange(per_ring) / per_ring
    circle = np.stack([np.cos(angles), np.sin(angles)], axis=1)  # (per_ring, 2)
    if d == 2:
        if normals is not None:
            raise ValueError("normals is only used in 3D")
        offsets = np.broadcast_to(circle, (n, per_ring, 2))
    else:
        offsets = np.broadcast_to(_fibonacci_sphere(per_ring), (n, per_ring, 3)).copy()
        if normals is not None:
            nrm = np.asarray(normals, dtype=float)
            if nrm.shape != (n, 3) or not np.all(np.isfinite(nrm)):
                raise ValueError(f"normals must have shape ({n}, 3) and be finite, got {nrm.shape}")
            length = np.linalg.norm(nrm, axis=1)
            has = length > 0
            if has.any():
                unit = nrm[has] / length[has, None]
                e1, e2 = _plane_basis(unit)
                offsets[has] = (
                    circle[None, :, :1] * e1[:, None, :] + circle[None, :, 1:] * e2[:, None, :]
                )
    return (q[:, None, :] + r[:, None, None] * offsets).reshape(n * per_ring, d)


def _resample(points, count):
    """count points equally spaced in arc length along a polyline, and unit tangents."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    points = points[np.concatenate([[True], seg > 0])]  # drop repeated vertices
    seg = seg[seg > 0]
    if seg.size == 0:
        raise ValueError("points must not all coincide")
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = s[-1]
    target = np.linspace(0.0, total, count) if count > 1 else np.array([0.5 * total])
    j = np.clip(np.searchsorted(s, target, side="right") - 1, 0, points.shape[0] - 2)
    t = (target - s[j]) / seg[j]
    delta = points[j + 1] - points[j]
    return points[j] + t[:, None] * delta, delta / seg[j][:, None]


def curve_seeds(
    points, count: int, radius: float = 0.0, per_ring: int = 1, phase: float = 0.0
) -> np.ndarray:
    """Seeds along a polyline, on it or on rings around it.

    Parameters
    ----------
    points : array_like, shape (k, d)
        Vertices of the curve (k >= 2, d = 2 or 3).
    count : int
        Stations, equally spaced in arc length from the first to the last vertex.
    radius : float
        0 puts one seed on the curve at each station.  Otherwise, per station,
        ``per_ring`` seeds at distance ``radius`` from the curve: in 3D on the
        circle perpendicular to the tangent, in 2D spread evenly along the
        normal from ``-radius`` to ``+radius``.
    per_ring : int
        Seeds per station when ``radius > 0``.
    phase : float
        3D: angle (radians) of the first seed on each circle.

    Returns
    -------
    ndarray, shape (count, d) or (count * per_ring, d)
        Station-major.
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[0] < 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"points must have shape (k >= 2, 2 or 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points contains NaN or Inf")
    count = check_count("count", count)
    per_ring = check_count("per_ring", per_ring)
    if not (math.isfinite(radius) and radius >= 0):
        raise ValueError(f"radius must be >= 0, got {radius!r}")
    at, tangent = _resample(p, count)
    if radius == 0:
        return at
    if p.shape[1] == 2:
        normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
        off = np.linspace(-1.0, 1.0, per_ring) if per_ring > 1 else np.array([1.0])
        seeds = at[:, None, :] + radius * off[None, :, None] * normal[:, None, :]
        return seeds.reshape(-1, 2)
    e1, e2 = _plane_basis(tangent)
    angles = float(phase) + 2.0 * math.pi * np.arange(per_ring) / per_ring
    ring = (
        np.cos(angles)[None, :, None] * e1[:, None, :]
        + np.sin(angles)[None, :, None] * e2[:, None, :]
    )
    return (at[:, None, :] + radius * ring).reshape(-1, 3)


def budget(seed_groups: Sequence, max_seeds: int) -> np.ndarray:
    """Keep at most ``max_seeds`` seeds, the most important groups first.

    Parameters
    ----------
    seed_groups : sequence of array_like, each (m_i, d)
        In decreasing importance (e.g. particle rings, curve seeds, grid).
    max_seeds : int

    Returns
    -------
    ndarray, shape (k, d)
        Whole groups in order while they fit; the first group that does not
        fit is thinned evenly (every j-th seed, so all its parts keep some);
        later groups are dropped.
    """
    max_seeds = check_count("max_seeds", max_seeds, minimum=0)
    groups = [np.asarray(g, dtype=float) for g in seed_groups]
    dims = {g.shape[1] for g in groups if g.ndim == 2 and g.size}
    for i, g in enumerate(groups):
        if g.ndim != 2 and g.size:
            raise ValueError(f"seed_groups[{i}] must have shape (m, d), got {g.shape}")
    if len(dims) > 1:
        raise ValueError(f"seed_groups have different dimensions {sorted(dims)}")
    d = dims.pop() if dims else 3
    out, room = [], max_seeds
    for g in groups:
        if room == 0:
            break
        g = g.reshape(-1, d)
        if g.shape[0] <= room:
            out.append(g)
            room -= g.shape[0]
        else:
            idx = (np.arange(room) * g.shape[0]) // room
            out.append(g[idx])
            room = 0
    return np.concatenate(out) if out else np.zeros((0, d))
