"""Preconditioned CG on regularised normal equations, with the stopping rule of every
iterative fit.

The fits minimise ``|W (A c - v)|^2 + shift |c|^2``.  An iterate is accepted when the
normal-equation residual is small against the misfit itself, the rule of LSQR::

    |A^T W r - shift c| <= rtol * |A| * |r|,        r = W (v - A c)

with |A| estimated from the iteration (the largest Rayleigh quotient of A^T W A it met, a
lower bound that is close after a few iterations).  Unlike a rule on the misfit's progress
it cannot stop on a plateau: at the least-squares optimum the left side is 0 whatever the
misfit.  A residual down to ``rounding`` of its start also ends the iteration (the fit is
exact to rounding).  ``iterations`` reaching ``maxiter`` first is reported, not hidden.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from jetsolve.errors import Cancelled

__all__ = ["RTOL", "MISFIT_TOL", "WINDOW", "ROUNDING", "NormalTrace", "normal_cg", "stop_reason"]

#: Default tolerance of the rule above.
RTOL = 1e-6
#: Default tolerance of the misfit rule: the estimated fall of |r|^2 still to come, relative
#: (|r| within about half of it of its optimum).
MISFIT_TOL = 1e-3
#: Iterations whose gains set the rate of the misfit rule.
WINDOW = 8
#: A normal-equation residual this far below its start is rounding.
ROUNDING = 1e-13


@dataclass
class NormalTrace:
    """What the iteration did: the residual norms, CG coefficients and why it stopped."""

    residuals: list = field(default_factory=list)  # |A^T W r - shift c| per iteration
    misfits: list = field(default_factory=list)  # |r| per iteration
    alphas: list = field(default_factory=list)
    betas: list = field(default_factory=list)
    gains: list = field(default_factory=list)  # alpha gamma: the fall of |r|^2 + shift |c|^2
    remaining: float = float("inf")  # estimated fall still to come, relative to |r|^2
    norm_estimate: float = 0.0  # |A|
    reason: str = ""
    converged: bool = False

    @property
    def relative_residual(self) -> float:
        """The last ``|A^T W r - shift c| / (|A| |r|)``."""
        if not self.residuals:
            return float("nan")
        scale = self.norm_estimate * max(self.misfits[-1], 1e-300)
        return self.residuals[-1] / scale if scale > 0 else float("inf")


def stop_reason(trace: NormalTrace, rtol: float, maxiter: int) -> str:
    """The report's words for how the iteration ended."""
    if trace.reason == "rounding":
        return "converged (residual at rounding)"
    if trace.reason == "misfit":
        return (
            f"converged (misfit within {trace.remaining:.0e} of its optimum, estimated; "
            f"normal residual {trace.relative_residual:.1e})"
        )
    if trace.converged:
        return f"converged (normal residual {trace.relative_residual:.1e} <= {rtol:g})"
    return (
        f"not converged: stopped at maxiter {maxiter} with normal residual "
        f"{trace.relative_residual:.1e} (tolerance {rtol:g})"
    )


def normal_cg(
    matvec: Callable,
    precondition: Callable,
    rhs,
    shift: float,
    data_norm2: float,
    *,
    x0=None,
    rtol: float = RTOL,
    misfit_tol: float = MISFIT_TOL,
    maxiter: int = 500,
    progress: Callable[[float], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
):
    """Solve ``(N + shift I) c = rhs`` with ``N = A^T W A``, ``rhs = A^T W v``.

    ``matvec(p)`` is N p (no shift), ``precondition(g)`` an SPD approximation of the inverse,
    ``data_norm2`` is |W v|^2 (the misfit follows from it without touching the samples).

    Returns (c, trace).
    """
    b = np.asarray(rhs, float)
    c = np.zeros_like(b) if x0 is None else np.array(x0, float)
    g = b - matvec(c) - shift * c if x0 is not None else b.copy()
    trace = NormalTrace()
    start = float(np.linalg.norm(g))
    floor = ROUNDING * max(float(np.linalg.norm(b)), start, 1e-300)

    def misfit() -> float:
        return float(np.sqrt(max(data_norm2 - c @ b - c @ g - shift * (c @ c), 0.0)))

    trace.residuals.append(start)
    trace.misfits.append(misfit())
    if start <= floor:
        trace.converged, trace.reason = True, "rounding"
        return c, trace
    z = precondition(g)
    p = z.copy()
    gamma = float(g @ z)
    for _ in range(maxiter):
        if should_stop is not None and should_stop():
            raise Cancelled("fit was cancelled")
        q = matvec(p)
        pp = float(p @ p)
        pq = float(p @ q)
        trace.norm_estimate = max(trace.norm_estimate, float(np.sqrt(max(pq / pp, 0.0))))
        delta = pq + shift * pp
        if not delta > 0:
            trace.reason = "breakdown"
            break
        alpha = gamma / delta
        c += alpha * p
        g -= alpha * (q + shift * p)
        trace.alphas.append(alpha)
        trace.gains.append(alpha * gamma)
        trace.residuals.append(float(np.linalg.norm(g)))
        trace.misfits.append(misfit())
        trace.remaining = _remaining(trace)
        if trace.residuals[-1] <= floor:
            trace.converged, trace.reason = True, "rounding"
        elif trace.relative_residual <= rtol:
            trace.converged, trace.reason = True, "tolerance"
        elif trace.remaining <= misfit_tol:
            trace.converged, trace.reason = True, "misfit"
        if progress is not None:
            progress(_progress(trace, rtol, maxiter))
        if trace.converged:
            break
        z = precondition(g)
        gamma_new = float(g @ z)
        beta = gamma_new / gamma if gamma > 0 else 0.0
        trace.betas.append(beta)
        gamma = gamma_new
        p = z + beta * p
    else:
        trace.reason = "maxiter"
    if progress is not None and trace.converged:
        progress(1.0)
    return c, trace


def _remaining(trace: NormalTrace) -> float:
    """The fall of |r|^2 over the last quarter of the iterations (at least ``WINDOW``),
    relative to |r|^2: CG's gains are the terms of its energy-norm error (Hestenes-Stiefel),
    so this is an estimate of the misfit still to gain a window ago, and more than is left
    now.  The window grows with the iterations, so a slow iteration's lull is no end."""
    gains = trace.gains
    window = max(WINDOW, len(gains) // 4)
    if len(gains) <= window:
        return float("inf")
    return float(sum(gains[-window:])) / max(trace.misfits[-1] ** 2, 1e-300)


def _progress(trace: NormalTrace, rtol: float, maxiter: int) -> float:
    """Fraction done: the residual's way down to the tolerance in log scale, or iterations."""
    first = trace.residuals[0] / max(trace.norm_estimate * trace.misfits[0], 1e-300)
    now = max(trace.relative_residual, 1e-300)
    span = np.log(max(first, 1e-300) / rtol)
    done = np.log(max(first, 1e-300) / now) / span if span > 0 else 1.0
    k = len(trace.alphas)
    return float(np.clip(max(done, k / maxiter), 0.0, 1.0))
