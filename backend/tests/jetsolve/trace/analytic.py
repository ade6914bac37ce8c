"""Fields with known streamlines, and each of them as the reference and the compiled tracer see it.

A test parametrised over :data:`TRACERS` runs once on the numpy reference tracer (the velocity
is a plain callable) and once on the compiled one (the velocity is a FastField: the analytic
field sampled on a grid and interpolated, or a JetField's exact sums).
"""

import numpy as np
from scipy.spatial import cKDTree

from jetsolve.field.jet_field import JetField
from jetsolve.trace._compiled_field import FastField
from jetsolve.trace.integrate import TraceParams

METHODS = ["rk4", "dopri5"]
TRACERS = ["reference", "compiled"]
BOX = dict(bounds_min=(-1.0, -1.0), bounds_max=(1.0, 1.0))


def rotation_2d(x):
    """Rigid counter-clockwise rotation: circles about the origin, |u| = r."""
    return np.stack([-x[:, 1], x[:, 0]], axis=1)


AXIS = np.array([1.0, 2.0, 2.0]) / 3.0


def rotation_3d(x):
    """Rigid rotation about AXIS: circles in planes perpendicular to it."""
    return np.cross(AXIS, x)


def uniform(x):
    return np.tile([1.0, 0.5], (x.shape[0], 1))


def zero(x):
    return np.zeros_like(x)


def saddle(x):
    """Divergence-free, a stagnation point at the origin."""
    return np.stack([x[:, 0], -x[:, 1]], axis=1)


_CENTRES = np.array([[-0.5, -0.4], [0.45, 0.3], [0.0, 0.6], [0.2, -0.5]])
_STRENGTHS = np.array([4.0, -3.0, 2.5, -2.0])


def _gaussian_vortices(x, centres, strengths, drift):
    d = x[:, None, :] - centres[None]
    w = strengths * np.exp(-(d**2).sum(-1) / 0.3**2)
    return np.stack([-(w * d[:, :, 1]).sum(1), (w * d[:, :, 0]).sum(1)], axis=1) + drift


def vortices(x):
    """Gaussian vortices on a drift: divergence-free (rotated gradient of a stream function)."""
    return _gaussian_vortices(x, _CENTRES, _STRENGTHS, [0.3, 0.1])


def vortex_pair(x):
    """Two counter-rotating Gaussian vortices, no drift."""
    return _gaussian_vortices(x, np.array([[-0.4, 0.0], [0.4, 0.0]]), np.array([3.0, -3.0]), 0.0)


#: Where each analytic field is sampled for the compiled tracer: (bounds_min, bounds_max, cell).
#: Linear fields are reproduced exactly by the cubic spline away from the grid's edge.
SAMPLING = {
    rotation_2d: ((-6.0, -6.0), (6.0, 6.0), 0.1),
    rotation_3d: ((-6.0,) * 3, (6.0,) * 3, 0.25),
    uniform: ((-4.0, -4.0), (4.0, 4.0), 0.1),
    zero: ((-2.0, -2.0), (2.0, 2.0), 0.5),
    saddle: ((-2.0, -2.0), (2.0, 2.0), 0.05),
    vortices: ((-1.3, -1.3), (1.3, 1.3), 0.02),
    vortex_pair: ((-1.3, -1.3), (1.3, 1.3), 0.02),
}


def velocity(tracer: str, fn):
    """``fn`` for the reference tracer; for the compiled one, ``fn`` sampled as in SAMPLING."""
    if tracer == "reference":
        return fn
    return FastField.sampled(fn, *SAMPLING[fn])


def jet_velocity(tracer: str, field: JetField):
    """A JetField's velocity: ``field.velocity`` (reference) or its exact compiled sums."""
    return field.velocity if tracer == "reference" else FastField.exact(field)


def cross(a, b):
    return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]


def params(method="rk4", **kw):
    base = dict(method=method, step=0.05, rtol=1e-9, atol=1e-12, max_step=0.1)
    base.update(kw)
    return TraceParams(**base)


def jets(d, n, seed, box=2.0):
    """n random particles (0- and 1-jets) in [-box, box]^d, sigma 0.6."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-box, box, (n, d))
    p = rng.normal(size=(n, d))
    mu = rng.normal(size=(n, d, d))
    mu -= np.trace(mu, axis1=1, axis2=2)[:, None, None] / d * np.eye(d)
    return JetField(q, p, mu, 0.6)


def assert_same_lines(ref, got, atol=0.0):
    """Same lines, stops and seeds; vertices and speeds bitwise (atol 0) or within atol."""
    assert len(ref) == len(got)
    for a, b in zip(ref, got):
        assert (a.stop_forward, a.stop_backward, a.closed) == (
            b.stop_forward,
            b.stop_backward,
            b.closed,
        )
        assert a.points.shape == b.points.shape and a.seed_index == b.seed_index
        np.testing.assert_array_equal(b.seed, a.seed)
        if atol == 0.0:
            np.testing.assert_array_equal(b.points, a.points)
            np.testing.assert_array_equal(b.speeds, a.speeds)
        else:
            np.testing.assert_allclose(b.points, a.points, rtol=0, atol=atol)
            np.testing.assert_allclose(
                b.speeds, a.speeds, rtol=0, atol=atol * max(1.0, float(a.speeds.max()))
            )


def min_distance_between_lines(lines):
    """The smallest distance between vertices of different lines, and a tree of all vertices."""
    owner = np.concatenate([np.full(line.points.shape[0], i) for i, line in enumerate(lines)])
    pts = np.concatenate([line.points for line in lines])
    tree = cKDTree(pts)
    dist, idx = tree.query(pts, k=64)
    other = owner[np.minimum(idx, pts.shape[0] - 1)] != owner[:, None]
    return float(np.where(other & np.isfinite(dist), dist, np.inf).min()), tree
