"""A solution measured against the solve's targets: unknowns unpacked, residuals, the field.

The residual of a solve is measured on the field itself (the solved particles with the
background's, ``combined_field``) at the constrained particles: the velocity everywhere, the
trace-free gradient at 1-jets, as relative errors and as a vector in the unknowns' layout
(the system's residual, which iterative refinement corrects).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from jetsolve.field.jet_field import JetField
from jetsolve.kernel.basis import from_sl_coords, remove_trace, to_sl_coords

__all__ = ["Check", "Targets", "Unpacker", "combined_field", "relative_size"]


class Unpacker:
    """Split a solution vector into momenta (n, d) and trace-free mu (n, d, d)."""

    def __init__(self, layout, order, d):
        self.idx_v = layout.offsets[:, None] + np.arange(d)
        self.ones = np.flatnonzero(order == 1)
        self.idx_g = layout.offsets[self.ones, None] + d + np.arange(d * d - 1)
        self.d = d

    def __call__(self, solution):
        n, d = self.idx_v.shape
        mu = np.zeros((n, d, d))
        if self.ones.size:
            mu[self.ones] = from_sl_coords(solution[self.idx_g], d)
        return solution[self.idx_v], mu


class Check(NamedTuple):
    """A field measured at the constrained particles against the targets."""

    vector: np.ndarray  # targets - field, in the unknowns' layout (the system's residual)
    velocity_error: float
    gradient_error: float


class Targets:
    """The functionals' target values and the residual of a field against them."""

    def __init__(self, q, tv, tg, order, layout):
        self.q, self.tv, self.tg = q, tv, tg
        self.ones = np.flatnonzero(order == 1)
        d = q.shape[1]
        self.idx_v = (layout.offsets[:, None] + np.arange(d)).ravel()
        self.idx_g = (layout.offsets[self.ones, None] + d + np.arange(d * d - 1)).ravel()
        self.total = layout.total
        self.scale = max(float(np.abs(tv).max(initial=0.0)), float(np.abs(tg).max(initial=0.0)))

    def check(self, field) -> Check:
        sample = field.velocity_and_gradient(self.q)
        r = np.zeros(self.total)
        r[self.idx_v] = (self.tv - sample.velocity).ravel()
        v_res = _relative_error(sample.velocity, self.tv)
        if not self.ones.size:
            return Check(r, v_res, 0.0)
        got = remove_trace(sample.gradient[self.ones])[0]
        r[self.idx_g] = to_sl_coords(self.tg[self.ones] - got).ravel()
        return Check(r, v_res, _relative_error(got, self.tg[self.ones]))

    def from_vector(self, r, velocity_slack: float = 0.0, gradient_slack: float = 0.0) -> Check:
        """The check whose residual vector is r, each error raised by its slack (absolute)."""
        d = self.q.shape[1]
        v_res = relative_size(
            float(np.abs(r[self.idx_v]).max(initial=0.0)) + velocity_slack, self.tv
        )
        if not self.ones.size:
            return Check(r, v_res, 0.0)
        diff = from_sl_coords(r[self.idx_g].reshape(self.ones.size, -1), d)
        g_res = relative_size(
            float(np.abs(diff).max(initial=0.0)) + gradient_slack, self.tg[self.ones]
        )
        return Check(r, v_res, g_res)


def _relative_error(got, want) -> float:
    return relative_size(float(np.abs(got - want).max(initial=0.0)), want)


def relative_size(err: float, want) -> float:
    scale = float(np.abs(want).max(initial=0.0))
    return err / scale if scale > 0 else err


def combined_field(q, momenta, mu, sigma, a, tol, background, backend="auto") -> JetField:
    if background is None or background.n == 0:
        return JetField(q, momenta, mu, sigma, a=a, tol=tol, backend=backend)
    bmu = (
        background.mu
        if background.mu is not None
        else np.zeros((background.n, q.shape[1], q.shape[1]))
    )
    return JetField(
        np.concatenate([q, background.positions]),
        np.concatenate([momenta, background.momenta]),
        np.concatenate([mu, bmu]),
        np.concatenate([sigma, background.sigma]),
        a=a,
        tol=tol,
        backend=backend,
    )
