"""The least-squares fit of particles on a full lattice: exact normal equations, two-level
Schwarz, CG to the optimum.

The route of ``grid_fit.fit_grid`` for particles on a full regular lattice (the grid layout
and every ratio fit) with one sigma and order, and sample weights made of per-axis weights
(all samples, or a regular sub-grid held out: ``weight_terms``).  The normal matrix comes from
per-axis sums (``lattice_normal``), the preconditioner from exact blocks of it
(``lattice_schwarz``), the right-hand side A^T W v from one adjoint over the samples
(``grid_design``), and ``normal_cg`` iterates until the misfit is at its optimum.
"""

from __future__ import annotations

import contextlib
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import numpy as np

from jetsolve.field.sampling import GridSpec
from jetsolve.fit.grid_design import GridDesign
from jetsolve.fit.lattice_normal import LatticeNormal, weight_terms
from jetsolve.fit.lattice_schwarz import LatticeSchwarz, schwarz_layout
from jetsolve.fit.least_squares import FIT_TOL
from jetsolve.fit.normal_cg import MISFIT_TOL, RTOL, normal_cg
from jetsolve.formats.jetz import Lattice, find_lattice

__all__ = ["LatticeProblem", "lattice_problem", "fit_lattice", "schwarz_note"]


class LatticeProblem(NamedTuple):
    """A fit the lattice route can take: the lattice and its sample weights as per-axis
    terms (``lattice_normal.weight_terms``)."""

    lattice: Lattice
    terms: list


def lattice_problem(grid: GridSpec, positions, sigma, order, weights=None):
    """The :class:`LatticeProblem` of a fit, or None when it is not one (scattered particles,
    several sigmas or orders, weights of another kind)."""
    q = np.asarray(positions, float)
    sig = np.atleast_1d(np.asarray(sigma, float))
    orders = np.atleast_1d(np.asarray(order, int))
    if np.ptp(sig) > 1e-12 * float(sig.max()) or np.ptp(orders) != 0:
        return None
    lattice = find_lattice(q)
    if lattice is None:
        return None
    terms = weight_terms(weights, grid.resolution)
    if terms is None:
        return None
    return LatticeProblem(lattice, terms)


def _axes(lattice: Lattice) -> list:
    return [o + np.arange(n) * h for o, h, n in zip(lattice.origin, lattice.spacing, lattice.shape)]


def fit_lattice(
    grid: GridSpec,
    velocity,
    problem: LatticeProblem,
    sigma: float,
    order: int,
    *,
    a: float = 1.0,
    ridge: float = 1e-8,
    x0=None,
    rtol: float = RTOL,
    misfit_tol: float = MISFIT_TOL,
    maxiter: int = 500,
    threads: int = 1,
    progress=None,
    should_stop=None,
):
    """Minimise ``|W (A c - v)|^2 + shift |c|^2`` (``grid_fit`` notes) on the lattice.

    ``threads`` > 1 runs each iteration's products (the Schwarz block groups, the coarse
    solve, the normal product's velocity components) on that many threads.

    Returns (c, trace, preconditioner) with c in the packing of ``assembly.unknown_layout``
    (particles in the lattice's 'ij' order).
    """
    d = grid.dim
    v = np.asarray(velocity, float).reshape(*grid.resolution, d)
    w = np.zeros(grid.resolution)
    for sign, factors in problem.terms:
        product = factors[0]
        for f in factors[1:]:
            product = np.multiply.outer(product, f)
        w += sign * product
    wv = v * w[..., None]
    normal = LatticeNormal(grid, _axes(problem.lattice), sigma, order, a, problem.terms)
    positions = problem.lattice.positions()
    rhs = GridDesign(grid, positions, sigma, order, a=a, tol=FIT_TOL).rmatvec(wv)
    shift = ridge * float(normal.diagonal().mean())
    spacing = float(np.mean(problem.lattice.spacing))
    precond = LatticeSchwarz(normal, shift, schwarz_layout(normal, spacing), parts=threads)
    with ThreadPoolExecutor(threads - 1) if threads > 1 else contextlib.nullcontext() as pool:
        c, trace = normal_cg(
            lambda p: normal.matvec(p, pool),
            lambda r: precond.apply(r, pool),
            rhs,
            shift,
            float(np.sum(wv * wv)),
            x0=x0,
            rtol=rtol,
            misfit_tol=misfit_tol,
            maxiter=maxiter,
            progress=progress,
            should_stop=should_stop,
        )
    return c, trace, precond


def schwarz_note(precond: LatticeSchwarz) -> str:
    """The preconditioner in the words of the fit's method."""
    lay = precond.layout
    return (
        f"two-level Schwarz (sub-boxes {lay.core}+{lay.overlap}, {precond.distinct} distinct, "
        f"coarse 1/{lay.coarse})"
    )
