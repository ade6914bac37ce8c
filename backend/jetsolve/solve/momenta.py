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
is narrow (particles along curves; ``band``: CG preconditioned by the
band's inner diagonals when the rest of the band is a separate, weak group, as
across a helix's turns, else banded Cholesky) or sparse LU (SuperLU).  Per-particle
sigma: LU.  ``ridge`` adds ``ridge * mean(diag M) * I`` (Tikhonov), trading
exactness for stability.  The condition number is the 1-norm estimate
||M||_1 ||M^-1||_1 (``factorised``).  The residual is measured on the field itself
(truncated at ``RESIDUAL_TOL``, ``residual``) and, when above ``REFINE_BELOW``, reduced by
iterative refinement; on the PCG route a refinement step is checked through the
kept band matrix, its truncation bound added to the reported residual.  The "combined"
gradient mode is in ``combined``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
from scipy.spatial import cKDTree

from jetsolve.field.jet_field import JetField
from jetsolve.kernel.basis import remove_trace, to_sl_coords
from jetsolve.kernel.truncation import particle_mass
from jetsolve.solve.assembly import assemble_system, unknown_layout
from jetsolve.solve.factorised import Factorised
from jetsolve.solve.residual import Targets, Unpacker, combined_field, relative_size

__all__ = ["REFINE_BELOW", "SolveError", "SolveResult", "solve_momenta"]

#: Above this condition estimate a warning says the targets may be met with wild momenta.
WARN_CONDITION = 1e6
#: 1-jets closer than this many sigma make the system ill-conditioned (measured, conventions page).
MIN_ONE_JET_SPACING = 0.75
#: Above this (without ridge) the solution cannot be trusted: the solve fails.
MAX_CONDITION = 1e14
#: Truncation of the field the residual is measured on (cutoff ~6.5 sigma).
RESIDUAL_TOL = 1e-14
#: Refinement stops once the system's residual is below this fraction of the largest target.
REFINE_BELOW = 1e-12
#: At most this many refinement steps (each one solve and one field evaluation).
_REFINE_STEPS = 2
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


def _condition_words(cond: float) -> str:
    return (
        f"the system is ill-conditioned (condition ~{cond:.1e}): particles are probably closer "
        "than "
        "~0.75 sigma, so the targets are met with large, oscillating momenta; increase the "
        "spacing, "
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

    unpack = Unpacker(layout, order, d)
    targets = Targets(q, tv, tg, order, layout)
    # The residual is measured on a field truncated far below tol, so it measures the
    # solve, not the evaluation's cutoff.  A truncated matrix differs from that field by
    # up to tol: iterative refinement against the field itself keeps the residual from
    # scaling with the condition number.  A step is taken only while the residual of the
    # (with ridge: regularised) system is above REFINE_BELOW of the targets, and kept only
    # if it lowers that residual; a dense matrix holds every pair, so it rarely needs one.
    check_tol = min(tol, RESIDUAL_TOL)
    # "auto" sends even small problems to numba here: below jet_field.FAST_PAIR_LIMIT the field
    # would use numpy, much slower on the 1-jet sums at the constrained particles
    field_backend = "numba" if backend == "auto" else backend

    def field_of(c):
        return combined_field(q, *unpack(c), sig, a, check_tol, background, field_backend)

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
    """The check of solution + correction from ``product`` = M_tol correction (PCG has it),
    instead of a new field sum.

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
    if max(relative_size(slack_v, targets.tv), relative_size(slack_g, targets.tg)) > SHORTCUT_SLACK:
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
            fact = Factorised(system, shift)
            return (fact, shift, *fact.solve_with_condition(rhs))
        except la.LinAlgError:
            if system.kind != "band":
                raise
        system = assemble_system(
            q, sig, order, a, tol=tol, banded=False, backend=backend, tree=tree
        )
        fact = Factorised(system, shift)
        return (fact, shift, *fact.solve_with_condition(rhs))
    except (la.LinAlgError, RuntimeError) as exc:
        raise SolveError(
            f"the system matrix is singular ({exc}); check for coincident particles or set ridge "
            "> 0"
        ) from None


def _diagonal(system) -> np.ndarray:
    if system.kind == "band":
        return system.matrix[system.width]
    if system.kind == "sparse":
        coo = system.matrix
        on = coo.row == coo.col
        return np.bincount(coo.row[on], weights=coo.data[on], minlength=system.layout.total)
    return np.diagonal(system.matrix)
