"""Spline curves through control points: polyline, centripetal Catmull-Rom, uniform B-spline.

Notes
-----
Splines are piecewise cubic with one piece per span; piece i covers
t in [i/m, (i+1)/m] with local u = m t - i, stored as power-basis coefficients
``r(u) = a + b u + c u^2 + e u^3`` of shape (m, 4, d).  Open curves with n control points
have m = n - 1 pieces, closed curves m = n.

- ``"polyline"``: r(u) = P_i + u (P_{i+1} - P_i).
- ``"catmull-rom"``: centripetal Catmull-Rom (alpha = 0.5; alpha = 0 is uniform) through
  every control point, written per span as a cubic Hermite with the tangents of the
  non-uniform Catmull-Rom spline (knot intervals d_ij = |P_j - P_i|^alpha)::

      m1 = d12 [(P1 - P0)/d01 - (P2 - P0)/(d01 + d12) + (P2 - P1)/d12]
      m2 = d12 [(P2 - P1)/d12 - (P3 - P1)/(d12 + d23) + (P3 - P2)/d23]

  It has continuous unit tangent; |r'| jumps at control points when alpha > 0.
- ``"bspline"``: uniform cubic B-spline (C2) with the control points as de Boor points;
  it passes near, not through, interior control points.

Open Catmull-Rom and B-splines get phantom end points by reflection,
P_{-1} = 2 P_0 - P_1 and P_n = 2 P_{n-1} - P_{n-2}, so both start at P_0 and end at
P_{n-1} (the B-spline with zero curvature there).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from jetsolve.geometry.curves import Curve

__all__ = ["SPLINE_KINDS", "CENTRIPETAL_ALPHA", "SplineCurve"]

SPLINE_KINDS = ("polyline", "catmull-rom", "bspline")
#: Centripetal Catmull-Rom exponent (0 would be uniform, 1 chordal).
CENTRIPETAL_ALPHA = 0.5


def _spline_coefficients(points: np.ndarray, kind: str, closed: bool, alpha: float) -> np.ndarray:
    """Power-basis coefficients (m, 4, d) of the spline's pieces (module Notes)."""
    n = points.shape[0]
    if kind == "polyline":
        start = points
        end = np.roll(points, -1, axis=0) if closed else points[1:]
        start = start[: end.shape[0]]
        z = np.zeros_like(start)
        return np.stack([start, end - start, z, z], axis=1)
    if closed:
        ext = np.concatenate([points[-1:], points, points[:2]])
    else:
        ext = np.concatenate(
            [2 * points[:1] - points[1:2], points, 2 * points[-1:] - points[-2:-1]]
        )
    m = n if closed else n - 1
    P0, P1, P2, P3 = (ext[k : k + m] for k in range(4))
    if kind == "bspline":
        a = (P0 + 4 * P1 + P2) / 6
        b = (P2 - P0) / 2
        c = (P0 - 2 * P1 + P2) / 2
        e = (-P0 + 3 * P1 - 3 * P2 + P3) / 6
        return np.stack([a, b, c, e], axis=1)
    knot = np.linalg.norm(np.diff(ext, axis=0), axis=1) ** alpha
    d01, d12, d23 = (knot[k : k + m, None] for k in range(3))
    m1 = d12 * ((P1 - P0) / d01 - (P2 - P0) / (d01 + d12) + (P2 - P1) / d12)
    m2 = d12 * ((P2 - P1) / d12 - (P3 - P1) / (d12 + d23) + (P3 - P2) / d23)
    return np.stack([P1, m1, 3 * (P2 - P1) - 2 * m1 - m2, 2 * (P1 - P2) + m1 + m2], axis=1)


@dataclass(frozen=True, eq=False)
class SplineCurve(Curve):
    """A polyline, centripetal Catmull-Rom or uniform cubic B-spline through control points.

    Parameters
    ----------
    control_points : array_like, shape (n, d)
        d in {2, 3}; n >= 2 (open) or n >= 3 (closed); consecutive points distinct
        (including last-to-first when closed).
    kind : {"polyline", "catmull-rom", "bspline"}
    closed : bool
    alpha : float
        Catmull-Rom knot exponent in [0, 1]: 0.5 centripetal (default), 0 uniform.

    Attributes
    ----------
    coefficients : ndarray, shape (m, 4, d)
        Power-basis coefficients per piece (module Notes).
    """

    control_points: np.ndarray
    kind: str = "catmull-rom"
    closed: bool = False
    alpha: float = CENTRIPETAL_ALPHA
    coefficients: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        pts = np.array(self.control_points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] not in (2, 3):
            raise ValueError(f"control_points must have shape (n, 2) or (n, 3), got {pts.shape}")
        if not np.all(np.isfinite(pts)):
            raise ValueError("control_points must be finite")
        if self.kind not in SPLINE_KINDS:
            raise ValueError(f"kind must be one of {SPLINE_KINDS}, got {self.kind!r}")
        if not isinstance(self.closed, (bool, np.bool_)):
            raise ValueError(f"closed must be a bool, got {self.closed!r}")
        need = 3 if self.closed else 2
        if pts.shape[0] < need:
            raise ValueError(
                f"control_points needs at least {need} points for a "
                f"{'closed' if self.closed else 'open'} "
                f"curve, got {pts.shape[0]}"
            )
        if isinstance(self.alpha, bool) or not (0.0 <= float(self.alpha) <= 1.0):
            raise ValueError(f"alpha must lie in [0, 1], got {self.alpha!r}")
        steps = np.linalg.norm(
            np.diff(np.concatenate([pts, pts[:1]]) if self.closed else pts, axis=0), axis=1
        )
        scale = float(np.ptp(pts, axis=0).max())
        if np.any(steps <= 1e-12 * scale):
            k = int(np.argmax(steps <= 1e-12 * scale))
            raise ValueError(
                f"control_points {k} and {(k + 1) % pts.shape[0]} coincide ({pts[k].tolist()}); "
                "consecutive control points must be distinct"
            )
        pts.setflags(write=False)
        coeffs = _spline_coefficients(pts, self.kind, bool(self.closed), float(self.alpha))
        coeffs.setflags(write=False)
        object.__setattr__(self, "control_points", pts)
        object.__setattr__(self, "closed", bool(self.closed))
        object.__setattr__(self, "alpha", float(self.alpha))
        object.__setattr__(self, "coefficients", coeffs)

    @property
    def dim(self) -> int:
        return int(self.control_points.shape[1])

    @property
    def n_pieces(self) -> int:
        return int(self.coefficients.shape[0])

    def _evaluate(self, t: np.ndarray, nu: int) -> np.ndarray:
        m = self.n_pieces
        i = np.minimum((t * m).astype(int), m - 1)
        u = (t * m - i)[:, None]
        a, b, c, e = (self.coefficients[i, k] for k in range(4))
        if nu == 0:
            return a + u * (b + u * (c + u * e))
        if nu == 1:
            return m * (b + u * (2 * c + 3 * u * e))
        return m * m * (2 * c + 6 * u * e)
