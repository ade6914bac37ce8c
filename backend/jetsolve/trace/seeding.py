"""Where streamlines start: seed generators, a seed budget, and evenly spaced 2D lines.

Notes
-----
Evenly spaced streamlines follow B. Jobard and W. Lefer, "Creating evenly-spaced
streamlines of arbitrary density", Visualization in Scientific Computing 1997:
a new line starts at a *valid* seed, at least ``d_sep`` from every accepted
line, and stops when it comes closer than ``d_test`` to another line; the next
seeds are taken at distance ``d_sep`` on both sides of the accepted lines.

The original algorithm traces one candidate at a time, which in Python costs
a field call per stage per line.  Here the candidates of a *generation* are
traced together (vectorised: one field call per stage for all of them) and
then accepted one by one in priority order, so that every accepted line meets
the Jobard-Lefer conditions with respect to all lines accepted before it:

1. during tracing, a head stops near the lines of earlier generations
   (:class:`~jetsolve.trace.termination.Proximity`), and candidates arbitrate among
   themselves through their seeds (:class:`~jetsolve.trace.termination.SeedContact`:
   a head stops at the seed of a higher-priority candidate and kills the
   lower-priority candidates whose seed it passes);
2. acceptance: each candidate is cut, outwards from its seed, at its first
   vertex closer than ``d_test`` to an already accepted line of the same
   generation, and rejected when its seed is closer than ``d_sep`` to one.

Proximity (a step coming closer than ``d_test`` is dropped) and the seed
check against earlier generations keep the spacing across generations, the
acceptance pass within one; seed contact only saves work (a killed candidate
would have been rejected, a stopped head cut).  So every two vertices of
different lines are at least ``d_test`` apart (with a step h <= d_test, the
polylines themselves stay at least ``sqrt(d_test^2 - h^2/4)`` apart).  The
first generation is seeded on a jittered grid of spacing ``4 d_sep`` (after
the caller's ``initial_seeds``) so that few generations cover the box; later
generations use the Jobard-Lefer side seeds of the lines accepted so far.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator, Sequence

import numpy as np
from scipy.spatial import cKDTree

from jetsolve.trace._compiled import FastField, evenly_spaced_fast
from jetsolve.trace.integrate import (
    Streamline,
    TraceCancelled,
    TraceParams,
    join_heads,
    standard_events,
    trace_heads,
)
from jetsolve.trace.termination import Proximity, SeedContact

__all__ = [
    "grid_seeds_3d",
    "plane_seeds",
    "particle_ring_seeds",
    "curve_seeds",
    "budget",
    "evenly_spaced_lines",
]

Velocity = Callable[[np.ndarray], np.ndarray]

# Spacing of the first generation's seeds, in units of d_sep.
COARSE_SPACING = 4.0
# Candidates traced per generation, at most this many times the lines still wanted.
CANDIDATES_PER_LINE = 3


def _rng(seed) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is None or (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool)):
        return np.random.default_rng(seed)
    raise ValueError(f"seed must be an int, a numpy Generator or None, got {seed!r}")


def _check_count(name, value, minimum=1) -> int:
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
    count = _check_count("count", count)
    if not 0.0 <= float(jitter) <= 1.0:
        raise ValueError(f"jitter must be in [0, 1], got {jitter!r}")
    rng = _rng(seed)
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
    per_ring = _check_count("per_ring", per_ring)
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
    count = _check_count("count", count)
    per_ring = _check_count("per_ring", per_ring)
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
    max_seeds = _check_count("max_seeds", max_seeds, minimum=0)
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


# --------------------------------------------------------------------------
# Evenly spaced 2D streamlines


def _check_evenly_spaced(params, d_sep, d_test_ratio, max_lines, initial_seeds):
    if not isinstance(params, TraceParams):
        raise ValueError(f"params must be a TraceParams, got {type(params).__name__}")
    if params.dim != 2:
        raise ValueError(
            "params must have 2D bounds (bounds_min, bounds_max) for evenly spaced lines"
        )
    if not (isinstance(d_sep, (int, float)) and math.isfinite(d_sep) and d_sep > 0):
        raise ValueError(f"d_sep must be a finite number > 0, got {d_sep!r}")
    if not (isinstance(d_test_ratio, (int, float)) and 0 < d_test_ratio <= 1):
        raise ValueError(f"d_test_ratio must be in (0, 1], got {d_test_ratio!r}")
    d_test = float(d_test_ratio) * float(d_sep)
    if params.step > d_test:
        raise ValueError(f"params.step must be <= d_test = {d_test:g}, got {params.step:g}")
    max_lines = _check_count("max_lines", max_lines)
    if initial_seeds is None:
        seeds = np.zeros((0, 2))
    else:
        seeds = np.asarray(initial_seeds, dtype=float)
        if seeds.ndim != 2 or seeds.shape[1] != 2 or not np.all(np.isfinite(seeds)):
            raise ValueError(f"initial_seeds must be finite with shape (k, 2), got {seeds.shape}")
    return d_test, max_lines, seeds


def _inside(points, lo, hi):
    return np.all((points >= lo) & (points <= hi), axis=1)


def _thin(points, cell):
    """Indices of the first point (priority order) in every grid cell, sorted."""
    keys = np.floor(points / cell).astype(np.int64)
    _, first = np.unique(keys, axis=0, return_index=True)
    return np.sort(first)


def _side_seeds(lines: Sequence[Streamline], d_sep, stride):
    """Jobard-Lefer candidates: d_sep off both sides of every stride-th vertex."""
    out = []
    for line in lines:
        p = line.points
        if p.shape[0] < 2:
            continue
        tangent = np.gradient(p, axis=0)[::stride]
        norm = np.linalg.norm(tangent, axis=1)
        ok = norm > 0
        normal = np.stack([-tangent[ok, 1], tangent[ok, 0]], axis=1) / norm[ok, None]
        base = p[::stride][ok]
        pair = np.stack([base + d_sep * normal, base - d_sep * normal], axis=1)
        out.append(pair.reshape(-1, 2))
    return np.concatenate(out) if out else np.zeros((0, 2))


def _cut(line: Streamline, lo: int, hi: int) -> Streamline:
    if lo == 0 and hi == line.points.shape[0] - 1:
        return line
    points = line.points[lo : hi + 1]
    speeds = line.speeds[lo : hi + 1]
    return Streamline(
        points=points,
        speeds=speeds,
        seed=line.seed,
        seed_index=line.seed_index - lo,
        stop_forward="proximity" if hi < line.points.shape[0] - 1 else line.stop_forward,
        stop_backward="proximity" if lo > 0 else line.stop_backward,
        closed=False,
    )


def _accept(candidates: list[Streamline], d_sep, d_test, room: int) -> list[Streamline]:
    """Accept candidates in priority order, cutting them at lines accepted before."""
    ids = [i for i, line in enumerate(candidates) if line.points.shape[0] >= 2]
    if not ids:
        return []
    sizes = np.array([candidates[i].points.shape[0] for i in ids])
    pts = np.concatenate([candidates[i].points for i in ids])
    owner = np.repeat(np.arange(len(ids)), sizes)
    local = np.arange(pts.shape[0]) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    seed_index = np.array([candidates[i].seed_index for i in ids])

    tree = cKDTree(pts)
    pairs = tree.query_pairs(d_test, output_type="ndarray")
    o1, o2 = owner[pairs[:, 0]], owner[pairs[:, 1]]
    other = o1 != o2
    p1, p2, o1, o2 = pairs[other, 0], pairs[other, 1], o1[other], o2[other]
    low_first = o1 > o2  # the larger owner index has the lower priority
    lo_owner = np.where(low_first, o1, o2)
    hi_owner = np.where(low_first, o2, o1)
    lo_vertex = local[np.where(low_first, p1, p2)]
    hi_vertex = local[np.where(low_first, p2, p1)]
    # Seeds closer than d_sep to a higher-priority line: a conflict at the seed.
    seeds = np.array([candidates[i].seed for i in ids])
    near = cKDTree(seeds).sparse_distance_matrix(tree, d_sep, output_type="ndarray")
    s_owner, s_point = near["i"].astype(np.intp), near["j"].astype(np.intp)
    higher = owner[s_point] < s_owner
    lo_owner = np.concatenate([lo_owner, s_owner[higher]])
    hi_owner = np.concatenate([hi_owner, owner[s_point[higher]]])
    lo_vertex = np.concatenate([lo_vertex, seed_index[s_owner[higher]]])
    hi_vertex = np.concatenate([hi_vertex, local[s_point[higher]]])

    order = np.argsort(lo_owner, kind="stable")
    lo_owner, hi_owner, lo_vertex, hi_vertex = (
        lo_owner[order],
        hi_owner[order],
        lo_vertex[order],
        hi_vertex[order],
    )
    bounds = np.searchsorted(lo_owner, np.arange(len(ids) + 1))
    accepted = np.zeros(len(ids), dtype=bool)
    keep_lo = np.zeros(len(ids), dtype=np.intp)
    keep_hi = sizes - 1
    out = []
    for c in range(len(ids)):
        if len(out) >= room:
            break
        a, b = bounds[c], bounds[c + 1]
        lo, hi = 0, int(sizes[c]) - 1
        if b > a:
            ho, hv = hi_owner[a:b], hi_vertex[a:b]
            valid = accepted[ho] & (hv >= keep_lo[ho]) & (hv <= keep_hi[ho])
            if valid.any():
                v = lo_vertex[a:b][valid]
                k = int(seed_index[c])
                if np.any(v == k):
                    continue
                below, above = v[v < k], v[v > k]
                if below.size:
                    lo = int(below.max()) + 1
                if above.size:
                    hi = int(above.min()) - 1
        if hi - lo < 1:
            continue
        accepted[c] = True
        keep_lo[c], keep_hi[c] = lo, hi
        out.append(_cut(candidates[ids[c]], lo, hi))
    return out


def evenly_spaced_lines(
    velocity: Velocity,
    params: TraceParams,
    d_sep: float,
    d_test_ratio: float = 0.5,
    seed=0,
    max_lines: int = 1000,
    initial_seeds=None,
    should_stop: Callable[[], bool] | None = None,
) -> Iterator[list[Streamline]]:
    """Jobard-Lefer evenly spaced streamlines, one generation per yield.

    Parameters
    ----------
    velocity : callable
        ``(m, 2) -> (m, 2)``.
    params : TraceParams
        With 2D bounds; ``params.step <= d_test``.  DOPRI5 steps are capped at
        ``d_test`` so that no line can jump over another.
    d_sep : float
        Separation: seeds are at least ``d_sep`` from accepted lines.
    d_test_ratio : float
        ``d_test = d_test_ratio * d_sep``, in (0, 1].
    seed : int, numpy Generator or None
        Jitter of the first generation's grid and its order.
    max_lines : int
    initial_seeds : array_like, shape (k, 2), optional
        Tried first, in order.
    should_stop : callable, optional
        Polled between chunks of steps; True raises
        :class:`~jetsolve.trace.integrate.TraceCancelled`.

    Yields
    ------
    list of Streamline
        Lines accepted in a generation, in acceptance order (never empty).

    Raises
    ------
    ValueError
        Invalid parameters (checked before the first generation).
    """
    d_test, max_lines, first = _check_evenly_spaced(
        params, d_sep, d_test_ratio, max_lines, initial_seeds
    )
    rng = _rng(seed)
    pool = _first_pool(params, float(d_sep), rng, first)
    if isinstance(velocity, FastField):
        return evenly_spaced_fast(
            velocity, params, float(d_sep), d_test, pool, max_lines, should_stop
        )
    return _generations(velocity, params, float(d_sep), d_test, rng, max_lines, pool, should_stop)


def _first_pool(params, d_sep, rng, first):
    """The first seeds: the caller's, then a jittered grid of spacing COARSE_SPACING d_sep in random order."""
    lo = np.asarray(params.bounds_min)
    hi = np.asarray(params.bounds_max)
    spacing = COARSE_SPACING * d_sep
    n_cells = np.maximum(1, np.round((hi - lo) / spacing)).astype(int)
    grid = grid_seeds_3d(lo, hi, int(np.prod(n_cells)), rng, jitter=1.0)
    return np.concatenate([first, grid[rng.permutation(grid.shape[0])]])


def _generations(velocity, params, d_sep, d_test, rng, max_lines, pool, should_stop):
    lo = np.asarray(params.bounds_min)
    hi = np.asarray(params.bounds_max)
    trace_params = params
    if params.method == "dopri5":
        trace_params = dataclasses.replace(params, max_step=min(params.resolved_max_step, d_test))
    stride = max(1, int(round(0.5 * d_sep / params.step)))

    accepted_pts = np.zeros((0, 2))
    accepted_tree = None
    total = 0
    while total < max_lines and pool.shape[0]:
        if should_stop is not None and should_stop():
            raise TraceCancelled("evenly spaced streamlines cancelled")
        valid = _inside(pool, lo, hi)
        if accepted_tree is not None:
            dist, _ = accepted_tree.query(pool, k=1, distance_upper_bound=d_sep)
            valid &= dist >= d_sep
        pool = pool[valid]
        if not pool.shape[0]:
            break
        chosen = _thin(pool, d_sep)[: CANDIDATES_PER_LINE * (max_lines - total)]
        seeds = pool[chosen]
        rest = np.ones(pool.shape[0], dtype=bool)
        rest[chosen] = False
        pool = pool[rest]

        k = seeds.shape[0]
        events = standard_events(trace_params, 2 * k)
        contact = SeedContact(seeds, d_test, d_sep)
        events[1:1] = [Proximity(accepted_pts, d_test), contact]
        traces = trace_heads(
            velocity,
            np.repeat(seeds, 2, axis=0),
            np.tile([1.0, -1.0], k),
            trace_params,
            events,
            should_stop,
        )
        candidates = join_heads(traces, seeds, np.flatnonzero(contact.alive[:k]))
        new = _accept(candidates, d_sep, d_test, max_lines - total)
        if not new:
            continue
        total += len(new)
        yield new
        accepted_pts = np.concatenate([accepted_pts] + [line.points for line in new])
        accepted_tree = cKDTree(accepted_pts)
        pool = np.concatenate([pool, _side_seeds(new, d_sep, stride)])
