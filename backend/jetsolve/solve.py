"""Trace-constrained momentum solves (thesis 6.1-6.3, in the sl_d-reduced form).

Given constrained particles (position, sigma, order, target velocity and, for
1-jets, a target velocity gradient) and optionally a background field of free
particles, find momenta p and trace-free mu so that the total field has the
target velocity at every constrained particle and the target gradient
(trace removed) at every constrained 1-jet.

Notes
-----
The system is ``M c = t - background`` with M from ``assembly.assemble``.  One
shared sigma makes M symmetric positive definite: Cholesky (dense) or a sparse
factorisation of the truncated matrix.  Per-particle sigma: LU.  ``ridge``
adds ``ridge * mean(diag M) * I`` (Tikhonov), trading exactness for stability.
The condition number is the 1-norm estimate ||M||_1 ||M^-1||_1 (Higham's
estimator, scipy.sparse.linalg.onenormest).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import reverse_cuthill_mckee
from scipy.spatial import cKDTree

from .assembly import assemble, unknown_layout
from .basis import SL_BASIS, from_sl_coords, remove_trace, to_sl_coords
from .field import JetField

#: Above this condition estimate a warning says the targets may be met with wild momenta.
WARN_CONDITION = 1e6
#: 1-jets closer than this many sigma make the system ill-conditioned (measured, conventions page).
MIN_ONE_JET_SPACING = 0.75
#: Above this (without ridge) the solution cannot be trusted: the solve fails.
MAX_CONDITION = 1e14
#: Truncation of the field the residual is measured on (cutoff ~6.5 sigma).
RESIDUAL_TOL = 1e-14
#: The banded Cholesky is used while the band is at most this fraction of the unknowns and this many bytes.
BANDED_MAX_WIDTH_FRACTION = 0.25
BANDED_MAX_BYTES = 1 << 30
#: Reverse Cuthill-McKee is tried when the given order's band is wider than this fraction.
RCM_WIDTH_FRACTION = 0.02
#: Dense assembly up to this many unknowns; beyond, the truncated sparse matrix.
DENSE_LIMIT = 1500


class SolveError(ValueError):
    """A solve that cannot give a trustworthy answer, with the reason in words."""


@dataclass(frozen=True)
class SolveResult:
    """The solved momenta and how well they reproduce the targets.

    Attributes
    ----------
    momenta : ndarray, shape (n, d)
    mu : ndarray, shape (n, d, d)
        Trace-free matrix momenta (zero for 0-jets).
    velocity_residual : float
        max |u(q_a) - target_a| / max(max |target|, 1e-300) over constrained particles.
    gradient_residual : float
        Same for the trace-free gradient of 1-jets (0 without 1-jets).
    condition : float
        1-norm condition estimate of the system matrix.
    removed_trace : ndarray, shape (n,)
        Trace removed from each target gradient (0 for 0-jets).
    warnings : tuple of str
    method : str
        Which factorisation was used.
    """

    momenta: np.ndarray
    mu: np.ndarray
    velocity_residual: float
    gradient_residual: float
    condition: float
    removed_trace: np.ndarray
    warnings: tuple
    method: str

    @property
    def residual(self) -> float:
        return max(self.velocity_residual, self.gradient_residual)


def _as_inputs(positions, sigma, target_velocity, order, target_gradient):
    q = np.asarray(positions, dtype=float)
    if q.ndim != 2 or q.shape[1] not in (2, 3):
        raise ValueError(f"positions must have shape (n, 2) or (n, 3), got {q.shape}")
    n, d = q.shape
    sig = np.broadcast_to(np.asarray(sigma, dtype=float), (n,)).copy()
    tv = np.asarray(target_velocity, dtype=float)
    if tv.shape != (n, d):
        raise ValueError(f"target_velocity must have shape {(n, d)}, got {tv.shape}")
    order = np.zeros(n, dtype=int) if order is None else np.asarray(order, dtype=int)
    if order.shape != (n,) or not np.all((order == 0) | (order == 1)):
        raise ValueError(f"order must be an array of 0/1 of shape ({n},)")
    tg = np.zeros((n, d, d)) if target_gradient is None else np.asarray(target_gradient, dtype=float)
    if tg.shape != (n, d, d):
        raise ValueError(f"target_gradient must have shape {(n, d, d)}, got {tg.shape}")
    for name, arr in (("positions", q), ("sigma", sig), ("target_velocity", tv), ("target_gradient", tg)):
        if not np.all(np.isfinite(arr)):
            bad = int(np.argwhere(~np.isfinite(arr.reshape(n, -1)))[0, 0])
            raise ValueError(f"{name} of particle {bad} contains NaN or Inf")
    if np.any(sig <= 0):
        bad = int(np.argmin(sig))
        raise ValueError(f"sigma of particle {bad} must be > 0, got {sig[bad]}")
    return q, sig, tv, order, tg


def _check_spacing(q, sig, order) -> list[str]:
    """Fail on coincident particles; warn when 1-jets sit closer than MIN_ONE_JET_SPACING sigma."""
    tree = cKDTree(q)
    close = tree.query_pairs(1e-9 * float(sig.min()), output_type="ndarray")
    if close.size:
        i, j = (int(v) for v in close[0])
        raise SolveError(f"constrained particles {i} and {j} coincide at {q[i].tolist()}: the system is singular")
    if q.shape[0] < 2 or not np.any(order == 1):
        return []
    dist, nearest = tree.query(q, k=2)
    ratio = dist[:, 1] / np.maximum(sig, sig[nearest[:, 1]])
    ratio[order == 0] = np.inf
    worst = int(np.argmin(ratio))
    if ratio[worst] >= MIN_ONE_JET_SPACING:
        return []
    return [
        f"1-jet particle {worst} is {ratio[worst]:.2f} sigma from its neighbour "
        f"(below {MIN_ONE_JET_SPACING} sigma the gradient targets fight each other)"
    ]


class _Factorised:
    """A factorised system matrix: solve, transposed solve and a method name."""

    def __init__(self, matrix, symmetric: bool):
        self.n = matrix.shape[0]
        if sp.issparse(matrix):
            self.norm1 = float(abs(matrix).sum(axis=0).max())
            if symmetric and self._try_banded(matrix):
                return
            self._lu = spla.splu(matrix.tocsc(), permc_spec="COLAMD")
            self.method = "sparse LU (SuperLU, truncated kernel)"
            self.solve = self._lu.solve
            self.solve_t = lambda b: self._lu.solve(b, trans="T")
            return
        self.norm1 = float(np.abs(matrix).sum(axis=0).max())
        if symmetric:
            try:
                cho = la.cho_factor(matrix, lower=True, check_finite=False)
                self.method = "dense Cholesky"
                self.solve = lambda b: la.cho_solve(cho, b, check_finite=False)
                self.solve_t = self.solve
                return
            except la.LinAlgError:
                pass  # numerically indefinite: fall through to LU
        lu = la.lu_factor(matrix, check_finite=False)
        self.method = "dense LU"
        self.solve = lambda b: la.lu_solve(lu, b, check_finite=False)
        self.solve_t = lambda b: la.lu_solve(lu, b, trans=1, check_finite=False)

    def _try_banded(self, matrix) -> bool:
        """Banded Cholesky of a symmetric sparse matrix, in the better of the given and RCM order.

        Particles along a curve give a narrow band; a band this narrow factorises several
        times faster than SuperLU's general sparse LU (bench/README.md).
        """
        coo = matrix.tocoo()
        natural = np.arange(self.n)
        perm, rows, cols = natural, coo.row, coo.col
        width = int(np.abs(rows - cols).max(initial=0))
        if width > RCM_WIDTH_FRACTION * self.n:  # the given order (along curves) is usually good
            rcm = reverse_cuthill_mckee(matrix.tocsr(), symmetric_mode=True)
            position = np.empty(self.n, dtype=np.intp)
            position[rcm] = natural  # position[i]: where unknown i goes
            r, c = position[coo.row], position[coo.col]
            rcm_width = int(np.abs(r - c).max(initial=0))
            if rcm_width < width:
                perm, rows, cols, width = rcm, r, c, rcm_width
        if width + 1 > BANDED_MAX_WIDTH_FRACTION * self.n or (width + 1) * self.n * 8 > BANDED_MAX_BYTES:
            return False
        upper = rows <= cols
        band = np.zeros((width + 1, self.n))
        band[width + rows[upper] - cols[upper], cols[upper]] = coo.data[upper]
        try:
            factor = la.cholesky_banded(band, lower=False, check_finite=False)
        except la.LinAlgError:
            return False  # numerically indefinite: SuperLU with pivoting instead

        def solve(b):
            x = np.empty_like(b, dtype=float)
            x[perm] = la.cho_solve_banded((factor, False), b[perm], check_finite=False)
            return x

        self.method = f"banded Cholesky (truncated kernel, bandwidth {width})"
        self.solve = self.solve_t = solve
        return True

    def condition(self) -> float:
        op = spla.LinearOperator((self.n, self.n), matvec=self.solve, rmatvec=self.solve_t, dtype=float)
        inv_norm = spla.onenormest(op) if self.n > 4 else float(np.abs(self.solve(np.eye(self.n))).sum(axis=0).max())
        return float(self.norm1 * inv_norm)


def _condition_words(cond: float) -> str:
    return (
        f"the system is ill-conditioned (condition ~{cond:.1e}): particles are probably closer than "
        "~0.75 sigma, so the targets are met with large, oscillating momenta; increase the spacing, "
        "reduce sigma, or set ridge > 0 (e.g. 1e-8)"
    )


def solve_momenta(
    positions,
    sigma,
    target_velocity,
    order=None,
    target_gradient=None,
    *,
    a: float = 1.0,
    background: JetField | None = None,
    ridge: float = 0.0,
    tol: float = 1e-9,
    dense: bool | None = None,
) -> SolveResult:
    """Solve momenta (and trace-free mu) that reproduce velocity/gradient targets.

    Parameters
    ----------
    positions : array_like, shape (n, d)
    sigma : float or array_like, shape (n,)
    target_velocity : array_like, shape (n, d)
    order : array_like of int, shape (n,), optional
        0 or 1 per particle (default all 0).
    target_gradient : array_like, shape (n, d, d), optional
        ``target_gradient[a, i, l]`` = du_i/dx_l wanted at 1-jet a (ignored for 0-jets).
        Its trace is removed (a divergence-free field cannot have one) and reported.
    a : float
        Kernel blend (1 divergence-free).
    background : JetField, optional
        Free particles whose field is added; the constrained ones are solved around it.
    ridge : float
        Relative Tikhonov regularisation (>= 0).
    tol : float
        Kernel truncation tolerance for large systems and for the residual check.
    dense : bool, optional
        Force the dense (True) or truncated sparse (False) system; default by size.

    Returns
    -------
    SolveResult
    """
    q, sig, tv, order, tg = _as_inputs(positions, sigma, target_velocity, order, target_gradient)
    n, d = q.shape
    if ridge < 0 or not np.isfinite(ridge):
        raise ValueError(f"ridge must be >= 0, got {ridge}")
    if background is not None and background.dim != d:
        raise ValueError(f"background field has dim {background.dim}, particles have dim {d}")
    tg = np.where(order[:, None, None] == 1, tg, 0.0)
    tg, removed = remove_trace(tg)
    # Traces at round-off level (a frame-rotated template) are not the user's doing.
    removed = np.where(np.abs(removed) > 1e-12 * max(1.0, float(np.abs(tg).max(initial=0.0))), removed, 0.0)
    warnings: list[str] = []
    if np.any(removed):
        worst = int(np.argmax(np.abs(removed)))
        warnings.append(
            f"removed the trace of {int(np.sum(np.abs(removed) > 0))} target gradient(s) "
            f"(largest {removed[worst]:.3g} at particle {worst}): a divergence-free field has none"
        )
    if n == 0:
        empty = np.zeros((0, d))
        return SolveResult(empty, np.zeros((0, d, d)), 0.0, 0.0, 1.0, np.zeros(0), tuple(warnings), "none")
    warnings += _check_spacing(q, sig, order)

    rhs_v, rhs_g = tv.copy(), tg.copy()
    if background is not None and background.n:
        bg = background.velocity_and_gradient(q)
        rhs_v -= bg.velocity
        rhs_g -= bg.gradient
    layout = unknown_layout(order, d)
    use_dense = layout.total <= DENSE_LIMIT if dense is None else dense
    matrix, layout = assemble(q, sig, order, a, tol=tol, dense=use_dense)
    rhs = np.zeros(layout.total)
    rhs[(layout.offsets[:, None] + np.arange(d)).ravel()] = rhs_v.ravel()
    ones = np.flatnonzero(order == 1)
    if ones.size:
        idx_g = layout.offsets[ones, None] + d + np.arange(d * d - 1)
        rhs[idx_g.ravel()] = to_sl_coords(rhs_g[ones]).ravel()

    shift = ridge * float(np.mean(matrix.diagonal()))
    if ridge > 0:
        matrix = matrix + shift * (sp.identity(layout.total, format="csc") if sp.issparse(matrix) else np.eye(layout.total))
    symmetric = bool(np.ptp(sig) == 0)
    try:
        fact = _Factorised(matrix, symmetric)
    except (la.LinAlgError, RuntimeError) as exc:
        raise SolveError(f"the system matrix is singular ({exc}); check for coincident particles or set ridge > 0") from None
    solution = fact.solve(rhs)
    cond = fact.condition()
    if not np.all(np.isfinite(solution)) or (cond > MAX_CONDITION and ridge == 0):
        raise SolveError(
            f"the system is too ill-conditioned to trust (condition ~{cond:.1e}); "
            "increase the particle spacing, reduce sigma, or set ridge > 0"
        )
    if cond > WARN_CONDITION:
        warnings.append(_condition_words(cond))

    unpack = _Unpacker(layout, order, d)
    targets = _Targets(q, tv, tg, order)
    # The residual is checked (and refined) against a field truncated far below tol,
    # so it measures the solve, not the evaluation's cutoff.
    check_tol = min(tol, RESIDUAL_TOL)
    # A truncated (sparse) matrix differs from the field by up to tol: iterative
    # refinement against the field itself keeps the residual from scaling with
    # the condition number.  A dense matrix holds every pair exactly: no need.
    # With ridge the refined system is the regularised one.
    for _ in range(_REFINE_STEPS if sp.issparse(matrix) else 0):
        field = _combined_field(q, *unpack(solution), sig, a, check_tol, background)
        correction = fact.solve(targets.residual_vector(field, layout) - shift * solution)
        if not np.all(np.isfinite(correction)):
            break
        solution = solution + correction
    momenta, mu = unpack(solution)
    field = _combined_field(q, momenta, mu, sig, a, check_tol, background)
    v_res, g_res = targets.relative_errors(field)
    return SolveResult(momenta, mu, v_res, g_res, cond, removed, tuple(warnings), fact.method)


_REFINE_STEPS = 2


class _Unpacker:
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


class _Targets:
    """The functionals' target values and the residual of a field against them."""

    def __init__(self, q, tv, tg, order):
        self.q, self.tv, self.tg = q, tv, tg
        self.ones = np.flatnonzero(order == 1)

    def residual_vector(self, field, layout):
        sample = field.velocity_and_gradient(self.q)
        d = self.q.shape[1]
        r = np.zeros(layout.total)
        r[(layout.offsets[:, None] + np.arange(d)).ravel()] = (self.tv - sample.velocity).ravel()
        if self.ones.size:
            idx = layout.offsets[self.ones, None] + d + np.arange(d * d - 1)
            r[idx.ravel()] = to_sl_coords(self.tg[self.ones] - sample.gradient[self.ones]).ravel()
        return r

    def relative_errors(self, field):
        sample = field.velocity_and_gradient(self.q)
        v_res = _relative_error(sample.velocity, self.tv)
        if not self.ones.size:
            return v_res, 0.0
        got = remove_trace(sample.gradient[self.ones])[0]
        return v_res, _relative_error(got, self.tg[self.ones])


def _relative_error(got, want) -> float:
    scale = float(np.abs(want).max(initial=0.0))
    err = float(np.abs(got - want).max(initial=0.0))
    return err / scale if scale > 0 else err


def _combined_field(q, momenta, mu, sigma, a, tol, background) -> JetField:
    if background is None or background.n == 0:
        return JetField(q, momenta, mu, sigma, a=a, tol=tol)
    bmu = background.mu if background.mu is not None else np.zeros((background.n, q.shape[1], q.shape[1]))
    return JetField(
        np.concatenate([q, background.positions]),
        np.concatenate([momenta, background.momenta]),
        np.concatenate([mu, bmu]),
        np.concatenate([sigma, background.sigma]),
        a=a,
        tol=tol,
    )


def relative_gradient_targets(positions, sigma, target_velocity, templates, relative_mask, *, a=1.0, background=None, ridge=0.0, tol=1e-9):
    """Gradient targets for the "combined" mode of thesis Algorithm 4.

    For particles in ``relative_mask`` the target gradient is the gradient that
    the velocity-only solution (all constrained particles as 0-jets) already has
    at the particle, plus the template; elsewhere the template itself (absolute).

    Returns
    -------
    ndarray, shape (n, d, d)
    """
    templates = np.asarray(templates, dtype=float)
    relative_mask = np.asarray(relative_mask, dtype=bool)
    if not relative_mask.any():
        return templates
    q = np.asarray(positions, dtype=float)
    velocity_only = solve_momenta(q, sigma, target_velocity, a=a, background=background, ridge=ridge, tol=tol)
    n, d = q.shape
    field = _combined_field(q, velocity_only.momenta, np.zeros((n, d, d)), np.broadcast_to(np.asarray(sigma, float), (n,)), a, tol, background)
    base = field.velocity_and_gradient(q).gradient
    return np.where(relative_mask[:, None, None], base + templates, templates)


__all__ = ["SL_BASIS", "SolveError", "SolveResult", "solve_momenta", "relative_gradient_targets"]
