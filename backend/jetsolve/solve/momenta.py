"""Trace-constrained momentum solves (thesis 6.1-6.3, in the sl_d-reduced form).

Given constrained particles (position, sigma, order, target velocity and, for
1-jets, a target velocity gradient) and optionally a background field of free
particles, find momenta p and trace-free mu so that the total field has the
target velocity at every constrained particle and the target gradient
(trace removed) at every constrained 1-jet.

Notes
-----
The system is ``M c = t - background`` with M from ``assembly.assemble_system``
(compiled contracted blocks by default, the numpy reference on request).
One shared sigma makes M symmetric positive definite: dense Cholesky up to
``DENSE_LIMIT`` unknowns, else the truncated matrix in band form when its band
is narrow (particles along curves; ``band_solve.py``: CG preconditioned by the
band's inner diagonals when the rest of the band is a separate, weak group, as
across a helix's turns, else banded Cholesky) or sparse LU (SuperLU).  Per-particle
sigma: LU.  ``ridge`` adds ``ridge * mean(diag M) * I`` (Tikhonov), trading
exactness for stability.  The condition number is the 1-norm estimate
||M||_1 ||M^-1||_1 (LAPACK ?pocon/?gecon for dense factors, the same
Hager-Higham estimator through the band or sparse solves otherwise; on the PCG
route through the preconditioner's).  The residual is measured on the field itself
(truncated at ``RESIDUAL_TOL``) and, when above ``REFINE_BELOW``, reduced by
iterative refinement; on the PCG route a refinement step is checked through the
kept band matrix, its truncation bound added to the reported residual.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.linalg as la
import scipy.linalg.lapack as lapack
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from jetsolve.field.jet_field import JetField
from jetsolve.kernel.basis import SL_BASIS, from_sl_coords, remove_trace, to_sl_coords
from jetsolve.kernel.truncation import particle_mass
from jetsolve.solve.assembly import assemble_system, band_column_norms, unknown_layout
from jetsolve.solve.band import BandSolver

#: Above this condition estimate a warning says the targets may be met with wild momenta.
WARN_CONDITION = 1e6
#: 1-jets closer than this many sigma make the system ill-conditioned (measured, conventions page).
MIN_ONE_JET_SPACING = 0.75
#: Above this (without ridge) the solution cannot be trusted: the solve fails.
MAX_CONDITION = 1e14
#: Truncation of the field the residual is measured on (cutoff ~6.5 sigma).
RESIDUAL_TOL = 1e-14
#: Unit-vector steps of the condition estimator (LAPACK's dlacn2 allows 5; measured on the
#: bench and test systems, 2 gave the same estimate to within 5%, at 3 fewer solves).
CONDITION_ITERATIONS = 2
#: Refinement stops once the system's residual is below this fraction of the largest target.
REFINE_BELOW = 1e-12
#: A refinement step is checked through the kept truncated matrix while the truncation bound of
#: that check is at most this fraction of the targets (a tenth of REFINE_BELOW); else by the field.
SHORTCUT_SLACK = 1e-13
_BACKENDS = ("auto", "numpy", "numba")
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
    tg = (
        np.zeros((n, d, d)) if target_gradient is None else np.asarray(target_gradient, dtype=float)
    )
    if tg.shape != (n, d, d):
        raise ValueError(f"target_gradient must have shape {(n, d, d)}, got {tg.shape}")
    for name, arr in (
        ("positions", q),
        ("sigma", sig),
        ("target_velocity", tv),
        ("target_gradient", tg),
    ):
        if not np.all(np.isfinite(arr)):
            bad = int(np.argwhere(~np.isfinite(arr.reshape(n, -1)))[0, 0])
            raise ValueError(f"{name} of particle {bad} contains NaN or Inf")
    if np.any(sig <= 0):
        bad = int(np.argmin(sig))
        raise ValueError(f"sigma of particle {bad} must be > 0, got {sig[bad]}")
    return q, sig, tv, order, tg


def _check_spacing(q, sig, order, tree) -> list[str]:
    """Fail on coincident particles; warn when 1-jets sit closer than MIN_ONE_JET_SPACING sigma."""
    close = tree.query_pairs(1e-9 * float(sig.min()), output_type="ndarray")
    if close.size:
        i, j = (int(v) for v in close[0])
        raise SolveError(
            f"constrained particles {i} and {j} coincide at {q[i].tolist()}: the system is singular"
        )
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
    """A factorised system (``assembly.AssembledSystem``): solve, condition estimate and a method name.

    ``shift`` (ridge) is added to the diagonal before factorising.  The condition
    number is ||M||_1 times an estimate of ||M^-1||_1: LAPACK's ``?pocon`` /
    ``?gecon`` on dense factors, the same Hager-Higham estimator
    (``inverse_norm1_estimate``) through the solves of band and sparse factors.
    Both are lower bounds of the exact value, in practice within a small factor
    (tested against ``numpy.linalg.cond``).
    """

    def __init__(self, system, shift: float, pcg: bool = True):
        self.n = system.layout.total
        # b -> (refinement correction, M correction or None); the band route overrides it
        self.correct = lambda b: (self.solve(b), None)
        kind, matrix = system.kind, system.matrix
        self._band = None
        if kind == "band":
            band = matrix
            band[system.width] += shift
            # the diagonal of an SPD matrix is positive, so the shift adds to each column's sum
            norms = (
                band_column_norms(band)
                if system.column_norms is None
                else system.column_norms + shift
            )
            self.norm1 = float(norms.max())
            self._band = solver = BandSolver(
                band, system.width, int(system.layout.sizes.max()), pcg=pcg, inner=system.inner
            )
            index = system.index
            natural = bool(np.array_equal(index, np.arange(self.n)))

            def permuted(inner_solve):
                if natural:
                    return inner_solve

                def solve(b):
                    x = np.empty_like(b, dtype=float)
                    x[index] = inner_solve(b[index])
                    return x

                return solve

            self.solve = self.solve_t = permuted(solver.solve)
            self.correct = (
                solver.correction if natural else self._permuted_correction(solver, index)
            )
            self._estimator_solve = permuted(solver.estimator_solve)
            self._rcond = None
            return
        if kind == "sparse":
            coo = matrix
            if shift:
                coo.data[coo.row == coo.col] += shift
            self.norm1 = float(
                np.bincount(coo.col, weights=np.abs(coo.data), minlength=self.n).max(initial=0.0)
            )
            self._lu = spla.splu(coo.tocsc(), permc_spec="COLAMD")
            self.method = "sparse LU (SuperLU, truncated kernel)"
            self.solve = self._lu.solve
            self.solve_t = lambda b: self._lu.solve(b, trans="T")
            self._rcond = None
            return
        M = matrix
        if shift:
            M[np.diag_indices(self.n)] += shift
        self.norm1 = float(np.abs(M).sum(axis=0).max())
        if system.symmetric:
            try:
                cho = la.cho_factor(M, lower=True, check_finite=False)
                self.method = "dense Cholesky"
                self.solve = lambda b: la.cho_solve(cho, b, check_finite=False)
                self.solve_t = self.solve
                self._rcond = lambda: lapack.dpocon(cho[0], self.norm1, uplo="L")[0]
                return
            except la.LinAlgError:
                pass  # numerically indefinite: fall through to LU
        lu = la.lu_factor(M, check_finite=False)
        self.method = "dense LU"
        self.solve = lambda b: la.lu_solve(lu, b, check_finite=False)
        self.solve_t = lambda b: la.lu_solve(lu, b, trans=1, check_finite=False)
        self._rcond = lambda: lapack.dgecon(lu[0], self.norm1, norm="1")[0]

    @staticmethod
    def _permuted_correction(solver, index):
        def correct(b):
            x, product = solver.correction(b[index])
            out = np.empty_like(x)
            out[index] = x
            if product is None:
                return out, None
            back = np.empty_like(product)
            back[index] = product
            return out, back

        return correct

    @property
    def method(self) -> str:
        return self._band.method if self._band is not None else self._method

    @method.setter
    def method(self, value: str) -> None:
        self._method = value

    def solve_with_condition(self, rhs):
        """The solution of M x = rhs and the condition estimate."""
        if self._rcond is None and self._band is not None:
            # the estimator's solves go through the band solver's cheap approximation
            solve = self._estimator_solve
            return self.solve(rhs), self._estimate(
                solve, solve, solve(np.full(self.n, 1.0 / self.n))
            )
        # the estimator's first solve (ones / N) rides along with the right-hand side
        both = self.solve(np.column_stack([rhs, np.full(self.n, 1.0 / self.n)]))
        return both[:, 0], self.condition(both[:, 1])

    def condition(self, first=None) -> float:
        """1-norm condition estimate; ``first`` = solve(ones / n), if already computed."""
        if self._rcond is not None:
            rcond = float(self._rcond())
            return float(np.inf) if rcond <= 0 or not np.isfinite(rcond) else 1.0 / rcond
        return self._estimate(self.solve, self.solve_t, first)

    def _estimate(self, solve, solve_t, first) -> float:
        if self.n <= 4:
            inv_norm = float(np.abs(solve(np.eye(self.n))).sum(axis=0).max())
        else:
            inv_norm = inverse_norm1_estimate(solve, solve_t, self.n, first)
        return float(self.norm1 * inv_norm)


def inverse_norm1_estimate(
    solve, solve_t, n: int, first=None, max_iter: int = CONDITION_ITERATIONS
) -> float:
    """Lower bound of ||M^-1||_1 from a few solves: LAPACK's ``dlacn2`` (Hager 1984, Higham 1988).

    Parameters
    ----------
    solve, solve_t : callable
        x -> M^-1 x and x -> M^-T x, for vectors of shape (n,) or (n, k).
    n : int
    first : ndarray, shape (n,), optional
        solve(ones(n) / n), when the caller already has it (solved with the right-hand side).
    max_iter : int
        Unit-vector steps (``dlacn2`` allows 5).

    Notes
    -----
    Every quantity taken is ||M^-1 x||_1 / ||x||_1 for some x, so the result never exceeds
    the exact norm; in practice it is within a small factor (usually exact, tested against
    ``numpy.linalg.cond``).  It costs 1 + 2 max_iter solves at most (plus ``first``): the
    alternating-sign test vector of ``dlacn2`` is solved together with the first unit
    vector, and the last step skips the transposed solve that would only choose a next one.
    """
    y = solve(np.full(n, 1.0 / n)) if first is None else first
    est = float(np.abs(y).sum())
    xi = np.where(y >= 0, 1.0, -1.0)
    z = solve_t(xi)
    j = int(np.argmax(np.abs(z)))
    alt = np.where(np.arange(n) % 2 == 0, 1.0, -1.0) * (1.0 + np.arange(n) / (n - 1))
    alt_ratio = None
    for it in range(1, max_iter + 1):
        e = np.zeros(n)
        e[j] = 1.0
        if alt_ratio is None:
            both = solve(np.column_stack([e, alt]))
            y, alt_ratio = both[:, 0], float(np.abs(both[:, 1]).sum()) / float(np.abs(alt).sum())
        else:
            y = solve(e)
        previous, est = est, max(est, float(np.abs(y).sum()))
        new_xi = np.where(y >= 0, 1.0, -1.0)
        if it == max_iter or np.array_equal(new_xi, xi) or est <= previous:
            break  # converged (the sign pattern repeats, the estimate stopped growing) or out of steps
        xi = new_xi
        z = solve_t(xi)
        j_last, j = j, int(np.argmax(np.abs(z)))
        if abs(z[j_last]) == abs(z[j]):
            break
    return max(est, alt_ratio)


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
    backend: str = "auto",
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
    backend : {"auto", "numpy", "numba"}
        Assembly and residual evaluation: "numpy" is the reference, "numba" the
        compiled kernels (``_assembly_compiled``, ``field._pair_sums``), "auto" numba.

    Returns
    -------
    SolveResult
    """
    q, sig, tv, order, tg = _as_inputs(positions, sigma, target_velocity, order, target_gradient)
    n, d = q.shape
    if ridge < 0 or not np.isfinite(ridge):
        raise ValueError(f"ridge must be >= 0, got {ridge}")
    if backend not in _BACKENDS:
        raise ValueError(f"backend must be one of {_BACKENDS}, got {backend!r}")
    if background is not None and background.dim != d:
        raise ValueError(f"background field has dim {background.dim}, particles have dim {d}")
    tg = np.where(order[:, None, None] == 1, tg, 0.0)
    tg, removed = remove_trace(tg)
    # Traces at round-off level (a frame-rotated template) are not the user's doing.
    removed = np.where(
        np.abs(removed) > 1e-12 * max(1.0, float(np.abs(tg).max(initial=0.0))), removed, 0.0
    )
    warnings: list[str] = []
    if np.any(removed):
        worst = int(np.argmax(np.abs(removed)))
        warnings.append(
            f"removed the trace of {int(np.sum(np.abs(removed) > 0))} target gradient(s) "
            f"(largest {removed[worst]:.3g} at particle {worst}): a divergence-free field has none"
        )
    if n == 0:
        empty = np.zeros((0, d))
        return SolveResult(
            empty, np.zeros((0, d, d)), 0.0, 0.0, 1.0, np.zeros(0), tuple(warnings), "none"
        )
    tree = cKDTree(q)  # shared by the spacing checks and the pair search
    warnings += _check_spacing(q, sig, order, tree)

    rhs_v, rhs_g = tv.copy(), tg.copy()
    if background is not None and background.n:
        bg = background.velocity_and_gradient(q)
        rhs_v -= bg.velocity
        rhs_g -= bg.gradient
    layout = unknown_layout(order, d)
    use_dense = layout.total <= DENSE_LIMIT if dense is None else dense
    rhs = np.zeros(layout.total)
    rhs[(layout.offsets[:, None] + np.arange(d)).ravel()] = rhs_v.ravel()
    ones = np.flatnonzero(order == 1)
    if ones.size:
        idx_g = layout.offsets[ones, None] + d + np.arange(d * d - 1)
        rhs[idx_g.ravel()] = to_sl_coords(rhs_g[ones]).ravel()

    fact, shift, solution, cond = _factorise_and_solve(
        q, sig, order, a, tol, use_dense, ridge, backend, tree, rhs
    )
    if not np.all(np.isfinite(solution)) or (cond > MAX_CONDITION and ridge == 0):
        raise SolveError(
            f"the system is too ill-conditioned to trust (condition ~{cond:.1e}); "
            "increase the particle spacing, reduce sigma, or set ridge > 0"
        )
    if cond > WARN_CONDITION:
        warnings.append(_condition_words(cond))

    unpack = _Unpacker(layout, order, d)
    targets = _Targets(q, tv, tg, order, layout)
    # The residual is measured on a field truncated far below tol, so it measures the
    # solve, not the evaluation's cutoff.  A truncated matrix differs from that field by
    # up to tol: iterative refinement against the field itself keeps the residual from
    # scaling with the condition number.  A step is taken only while the residual of the
    # (with ridge: regularised) system is above REFINE_BELOW of the targets, and kept only
    # if it lowers that residual; a dense matrix holds every pair, so it rarely needs one.
    check_tol = min(tol, RESIDUAL_TOL)
    # "auto" sends even small problems to numba here (below field.FAST_PAIR_LIMIT the field
    # would use numpy, ~5 ms for 50 3D 1-jets against ~0.1 ms)
    field_backend = "numba" if backend == "auto" else backend
    field_of = lambda c: _combined_field(
        q, *unpack(c), sig, a, check_tol, background, field_backend
    )  # noqa: E731
    check = targets.check(field_of(solution))
    scale = max(targets.scale, float(np.abs(rhs).max(initial=0.0)))
    for _ in range(_REFINE_STEPS):
        system_residual = check.vector - shift * solution
        size = float(np.abs(system_residual).max(initial=0.0))
        if size <= REFINE_BELOW * scale:
            break
        correction, product = fact.correct(system_residual)
        if not np.all(np.isfinite(correction)):
            break
        candidate = solution + correction
        candidate_check = (
            None
            if product is None
            else _check_after(check, correction, product, shift, targets, unpack, sig, tol)
        )
        if candidate_check is None:
            candidate_check = targets.check(field_of(candidate))
        if float(np.abs(candidate_check.vector - shift * candidate).max(initial=0.0)) >= size:
            break
        solution, check = candidate, candidate_check
    momenta, mu = unpack(solution)
    return SolveResult(
        momenta,
        mu,
        check.velocity_error,
        check.gradient_error,
        cond,
        removed,
        tuple(warnings),
        fact.method,
    )


def _check_after(check, correction, product, shift, targets, unpack, sigma, tol):
    """The check of solution + correction from ``product`` = M_tol correction (PCG has it) instead of a new field sum.

    The field of the correction at the constrained particles is M_tol correction up to
    what truncation drops, at most tol * sum(m_b) for velocities and tol * sum(m_b / sigma_b)
    for gradients (``truncation.py``); the correction is ~tol of the solution, so that
    is far below the residual, and it is added to the reported errors as their bound.
    When that bound exceeds ``SHORTCUT_SLACK`` of the targets, the field is summed instead.
    """
    field_correction = (
        product - shift * correction
    )  # product: the band's M (ridge shift included) times it
    momenta, mu = unpack(correction)
    mass = particle_mass(momenta, mu, sigma)
    slack_v, slack_g = tol * float(mass.sum()), tol * float((mass / sigma).sum())
    if (
        max(_relative_size(slack_v, targets.tv), _relative_size(slack_g, targets.tg))
        > SHORTCUT_SLACK
    ):
        return None  # a large correction (ill-conditioned system): measure the field itself
    return targets.from_vector(check.vector - field_correction, slack_v, slack_g)


def _factorise_and_solve(q, sig, order, a, tol, use_dense, ridge, backend, tree, rhs):
    """Assemble, factorise and solve for ``rhs`` with a condition estimate.

    The band form falls back to sparse LU if it is numerically indefinite (its
    Cholesky fails, possibly only once PCG has given up and the whole band is factorised).
    """
    system = assemble_system(q, sig, order, a, tol=tol, dense=use_dense, backend=backend, tree=tree)
    shift = ridge * float(np.mean(_diagonal(system)))
    try:
        try:
            fact = _Factorised(system, shift)
            return (fact, shift, *fact.solve_with_condition(rhs))
        except la.LinAlgError:
            if system.kind != "band":
                raise
        system = assemble_system(
            q, sig, order, a, tol=tol, banded=False, backend=backend, tree=tree
        )
        fact = _Factorised(system, shift)
        return (fact, shift, *fact.solve_with_condition(rhs))
    except (la.LinAlgError, RuntimeError) as exc:
        raise SolveError(
            f"the system matrix is singular ({exc}); check for coincident particles or set ridge > 0"
        ) from None


def _diagonal(system) -> np.ndarray:
    if system.kind == "band":
        return system.matrix[system.width]
    if system.kind == "sparse":
        coo = system.matrix
        on = coo.row == coo.col
        return np.bincount(coo.row[on], weights=coo.data[on], minlength=system.layout.total)
    return np.diagonal(system.matrix)


#: At most this many refinement steps (each one solve and one field evaluation).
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


class _Check(NamedTuple):
    """A field measured at the constrained particles against the targets."""

    vector: np.ndarray  # targets - field, in the unknowns' layout (the system's residual)
    velocity_error: float
    gradient_error: float


class _Targets:
    """The functionals' target values and the residual of a field against them."""

    def __init__(self, q, tv, tg, order, layout):
        self.q, self.tv, self.tg = q, tv, tg
        self.ones = np.flatnonzero(order == 1)
        d = q.shape[1]
        self.idx_v = (layout.offsets[:, None] + np.arange(d)).ravel()
        self.idx_g = (layout.offsets[self.ones, None] + d + np.arange(d * d - 1)).ravel()
        self.total = layout.total
        self.scale = max(float(np.abs(tv).max(initial=0.0)), float(np.abs(tg).max(initial=0.0)))

    def check(self, field) -> _Check:
        sample = field.velocity_and_gradient(self.q)
        r = np.zeros(self.total)
        r[self.idx_v] = (self.tv - sample.velocity).ravel()
        v_res = _relative_error(sample.velocity, self.tv)
        if not self.ones.size:
            return _Check(r, v_res, 0.0)
        got = remove_trace(sample.gradient[self.ones])[0]
        r[self.idx_g] = to_sl_coords(self.tg[self.ones] - got).ravel()
        return _Check(r, v_res, _relative_error(got, self.tg[self.ones]))

    def from_vector(self, r, velocity_slack: float = 0.0, gradient_slack: float = 0.0) -> _Check:
        """The check whose residual vector is r, each error raised by its slack (an absolute bound)."""
        d = self.q.shape[1]
        v_res = _relative_size(
            float(np.abs(r[self.idx_v]).max(initial=0.0)) + velocity_slack, self.tv
        )
        if not self.ones.size:
            return _Check(r, v_res, 0.0)
        diff = from_sl_coords(r[self.idx_g].reshape(self.ones.size, -1), d)
        g_res = _relative_size(
            float(np.abs(diff).max(initial=0.0)) + gradient_slack, self.tg[self.ones]
        )
        return _Check(r, v_res, g_res)


def _relative_error(got, want) -> float:
    return _relative_size(float(np.abs(got - want).max(initial=0.0)), want)


def _relative_size(err: float, want) -> float:
    scale = float(np.abs(want).max(initial=0.0))
    return err / scale if scale > 0 else err


def _combined_field(q, momenta, mu, sigma, a, tol, background, backend="auto") -> JetField:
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


def relative_gradient_targets(
    positions,
    sigma,
    target_velocity,
    templates,
    relative_mask,
    *,
    a=1.0,
    background=None,
    ridge=0.0,
    tol=1e-9,
):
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
    velocity_only = solve_momenta(
        q, sigma, target_velocity, a=a, background=background, ridge=ridge, tol=tol
    )
    n, d = q.shape
    field = _combined_field(
        q,
        velocity_only.momenta,
        np.zeros((n, d, d)),
        np.broadcast_to(np.asarray(sigma, float), (n,)),
        a,
        tol,
        background,
    )
    base = field.velocity_and_gradient(q).gradient
    return np.where(relative_mask[:, None, None], base + templates, templates)


__all__ = ["SL_BASIS", "SolveError", "SolveResult", "solve_momenta", "relative_gradient_targets"]
