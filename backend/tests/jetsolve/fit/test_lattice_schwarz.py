"""lattice_schwarz: sub-box layouts, face cores widened to the kernel's reach, and the
preconditioner they make (SPD, same optimum, fewer distinct inverses)."""

import numpy as np
import pytest

from jetsolve.field.jet_field import JetField
from jetsolve.field.sampling import GridSpec, sample_velocity
from jetsolve.fit.grid_design import GridDesign
from jetsolve.fit.lattice_normal import LatticeNormal
from jetsolve.fit.lattice_schwarz import (
    LatticeSchwarz,
    SchwarzLayout,
    _axis_ranges,
    _block_bytes,
    face_cores,
    schwarz_layout,
)
from jetsolve.fit.least_squares import FIT_TOL
from jetsolve.fit.normal_cg import normal_cg


def _problem(d: int, order: int, m: int):
    """A field of random eddies on (3 m)^d samples, particles on an m^d lattice, sigma 1.5 h."""
    n = 3 * m
    grid = GridSpec((n,) * d, np.zeros(d), np.full(d, float(n)))
    rng = np.random.default_rng(d + order)
    src = JetField(rng.uniform(2, n - 2, (40, d)), rng.normal(size=(40, d)), None, 4.0)
    v = sample_velocity(src, grid, dtype=float)
    h = 3.0
    axes = [np.arange(m) * h + h / 2] * d
    normal = LatticeNormal(grid, axes, 1.5 * h, order)
    return grid, v, axes, normal, h


@pytest.mark.parametrize("m, core, overlap, low, high", [(30, 3, 2, 6, 6), (17, 2, 1, 4, 5)])
def test_cores_cover_every_index_once_and_overlap_within_the_axis(m, core, overlap, low, high):
    for faces in ((None, None), (low, high)):
        cores = _axis_ranges(m, core, 0, *faces)  # no overlap: the cores themselves
        np.testing.assert_array_equal(np.concatenate(cores), np.arange(m))
        ranges = _axis_ranges(m, core, overlap, *faces)
        for c, r in zip(cores, ranges, strict=True):
            lo, hi = max(0, c[0] - overlap), min(m, c[-1] + 1 + overlap)
            np.testing.assert_array_equal(r, np.arange(lo, hi))
    ranges = _axis_ranges(m, core, overlap, low, high)
    assert ranges[0].size == low + overlap and ranges[-1].size == high + overlap


def test_widened_faces_leave_three_classes_per_axis_and_the_same_optimum():
    grid, v, axes, normal, h = _problem(2, 0, 30)
    shift = 1e-8 * float(normal.diagonal().mean())
    base = schwarz_layout(normal, h)
    assert base.faces is not None  # widened by default when the lattice is large enough
    plain = SchwarzLayout(base.core, base.overlap, base.coarse)
    wide_pre = LatticeSchwarz(normal, shift, base)
    plain_pre = LatticeSchwarz(normal, shift, plain)
    assert wide_pre.distinct <= 9 < plain_pre.distinct
    # the byte estimate is what the factors take
    factors = sum(F.nbytes for _, F, _ in wide_pre.blocks)
    assert _block_bytes(normal, base) == factors
    # SPD: r . M r > 0 for any r, and M symmetric
    rng = np.random.default_rng(0)
    r, s = rng.normal(size=(2, normal.n * normal.width))
    assert r @ wide_pre.apply(r) > 0
    assert abs(r @ wide_pre.apply(s) - s @ wide_pre.apply(r)) <= 1e-5 * abs(r @ wide_pre.apply(r))
    q = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 2)
    rhs = GridDesign(grid, q, normal.sigma, 0, tol=FIT_TOL).rmatvec(v)
    data = float(np.sum(v * v))
    fits = [
        normal_cg(normal.matvec, pre.apply, rhs, shift, data, rtol=1e-10, misfit_tol=1e-12)
        for pre in (wide_pre, plain_pre)
    ]
    (c_wide, t_wide), (c_plain, t_plain) = fits
    assert t_wide.converged and t_plain.converged
    assert abs(t_wide.misfits[-1] / t_plain.misfits[-1] - 1.0) <= 1e-6
    assert len(t_wide.alphas) <= 1.5 * len(t_plain.alphas)


def test_face_cores_stay_within_the_corner_budget_for_3d_1_jets():
    _grid, _v, _axes, normal, _h = _problem(3, 1, 14)
    layout = schwarz_layout(normal, 3.0)
    for low, high in face_cores(normal, layout.core, layout.overlap):
        corner = (max(low, high) + layout.overlap) ** 3 * normal.width
        assert corner <= 2000


@pytest.mark.parametrize("d, order", [(3, 0), (3, 1), (2, 1)])
def test_threads_give_the_products_and_the_fit_of_one_thread(d, order):
    """The Schwarz apply in block groups on a pool and the normal product per velocity
    component on a pool equal the serial products; CG takes the same path."""
    from concurrent.futures import ThreadPoolExecutor

    grid, v, axes, normal, h = _problem(d, order, 8 if d == 3 else 20)
    shift = 1e-8 * float(normal.diagonal().mean())
    layout = schwarz_layout(normal, h)
    serial = LatticeSchwarz(normal, shift, layout)
    grouped = LatticeSchwarz(normal, shift, layout, parts=2)
    rhs = GridDesign(
        grid,
        np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, d),
        1.5 * h,
        order,
        tol=FIT_TOL,
    ).rmatvec(v)
    r = np.random.default_rng(1).normal(size=rhs.size)
    with ThreadPoolExecutor(1) as pool:
        np.testing.assert_allclose(
            normal.matvec(r, pool),
            normal.matvec(r),
            rtol=0,
            atol=1e-12 * np.abs(normal.matvec(r)).max(),
        )
        applied = serial.apply(r)
        np.testing.assert_allclose(
            grouped.apply(r, pool), applied, rtol=0, atol=1e-6 * np.abs(applied).max()
        )
        data = float(np.sum(v * v))
        c1, t1 = normal_cg(normal.matvec, serial.apply, rhs, shift, data, maxiter=100)
        c2, t2 = normal_cg(
            lambda p: normal.matvec(p, pool),
            lambda g: grouped.apply(g, pool),
            rhs,
            shift,
            data,
            maxiter=100,
        )
    assert t2.reason == t1.reason
    assert abs(len(t2.alphas) - len(t1.alphas)) <= 2
    assert t2.misfits[-1] == pytest.approx(t1.misfits[-1], rel=1e-6)
