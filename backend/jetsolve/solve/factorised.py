"""A factorised collocation system: its solves and the 1-norm condition estimate.

The storage form of ``assembly.AssembledSystem`` picks the factorisation: dense Cholesky
(LU if it is numerically indefinite) or dense LU, the band solver of ``band`` (CG
preconditioned by the band's inner diagonals, or banded Cholesky), or sparse LU (SuperLU).
The condition number is ||M||_1 times an estimate of ||M^-1||_1: LAPACK's ``?pocon`` /
``?gecon`` on dense factors, the Hager-Higham estimator (``inverse_norm1_estimate``) through
the band or sparse solves otherwise (on the PCG route through the preconditioner's).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.linalg.lapack as lapack
import scipy.sparse.linalg as spla

from jetsolve.solve.assembly import band_column_norms
from jetsolve.solve.band import BandSolver

__all__ = ["CONDITION_ITERATIONS", "Factorised", "inverse_norm1_estimate"]

#: Unit-vector steps of the condition estimator (LAPACK's dlacn2 allows 5; on the bench and
#: test systems 2 give about the same estimate, with 3 fewer solves).
CONDITION_ITERATIONS = 2


class Factorised:
    """A factorised system (``assembly.AssembledSystem``): solves, condition estimate, method.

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
            # converged (the sign pattern repeats, the estimate stopped growing) or out of steps
            break
        xi = new_xi
        z = solve_t(xi)
        j_last, j = j, int(np.argmax(np.abs(z)))
        if abs(z[j_last]) == abs(z[j]):
            break
    return max(est, alt_ratio)
