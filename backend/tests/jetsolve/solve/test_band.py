"""The band solver's PCG route (inner diagonals as preconditioner) against direct band
Cholesky and dense algebra."""

import numpy as np
import pytest
import scipy.linalg as la

from jetsolve.field.jet_field import JetField
from jetsolve.kernel.basis import remove_trace
from jetsolve.solve import band as band_solve
from jetsolve.solve.assembly import assemble_system
from jetsolve.solve.momenta import REFINE_BELOW, solve_momenta


def _helix(n, spacing=1.0, pitch=4.0):
    t = np.arange(n) * spacing / np.hypot(4.0, pitch / (2 * np.pi))
    return np.stack([4 * np.cos(t), 4 * np.sin(t), pitch / (2 * np.pi) * t], 1)


def _helix_band(n=120, spacing=1.0, pitch=4.0):
    q = _helix(n, spacing, pitch)
    system = assemble_system(q, np.ones(n), np.ones(n, int), 1.0, tol=1e-9)
    assert system.kind == "band"
    return system.matrix, system.width


def _dense(band, width):
    n = band.shape[1]
    m = np.zeros((n, n))
    for k in range(width + 1):
        i = np.arange(n - k)
        m[i, i + k] = m[i + k, i] = band[width - k, k:]
    return m


def test_helix_band_has_a_hole_between_the_curve_and_the_next_turn():
    band, width = _helix_band()
    mags = band_solve.diagonal_magnitudes(band)
    assert np.array_equal(mags, np.abs(band).max(axis=1)[::-1])  # the compiled scan, in numpy
    inner = band_solve.inner_width(mags, 11)
    assert 0 < inner <= band_solve.MAX_INNER_FRACTION * width
    nonzero = np.flatnonzero(mags)
    gap = np.argmax(np.diff(nonzero))  # the widest run of empty diagonals
    end_inner, start_outer = nonzero[gap], nonzero[gap + 1]
    assert start_outer - end_inner > 100 and mags[width] > 0  # the next turn, far out in the band
    # the trimmed tail of the inner group is negligible against the diagonal
    assert (
        inner <= end_inner
        and mags[inner + 1 : end_inner + 1].max(initial=0) <= band_solve.INNER_TRIM * mags[0]
    )


def test_inner_width_of_a_made_up_band():
    mags = np.array([4.0, 1.0, 0.5, 0.0, 0.0, 1e-3, 2e-3, 0.0, 0.0, 0.0, 7.0])
    assert band_solve.inner_width(mags, min_gap=3) == 6  # the run of two zeros is inside the group
    assert band_solve.inner_width(mags, min_gap=2) == 2
    assert band_solve.inner_width(np.array([4.0, 1.0, 1e-9]), 2) == 1  # negligible tail trimmed
    assert band_solve.inner_width(np.array([4.0, 1.0, 0.5]), 2) == 2  # no hole: the whole band


def test_symmetric_band_matvec_is_the_dense_product():
    band, width = _helix_band()
    x = np.random.default_rng(0).normal(size=band.shape[1])
    got = band_solve.symmetric_band_matvec(band, width, x)
    want = _dense(band, width) @ x
    assert np.abs(got - want).max() <= 1e-13 * np.abs(want).max()


def test_narrow_band_cholesky_matches_lapack_and_refuses_indefinite_matrices():
    band, width = _helix_band()
    inner = np.asfortranarray(band[width - 50 :])
    want = la.cholesky_banded(inner.copy(order="F"), lower=False)
    got = band_solve.cholesky_band(inner.copy(order="F"))
    assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max()
    bad = inner.copy(order="F")
    bad[-1, 37] = -1.0  # a negative diagonal entry
    with pytest.raises(la.LinAlgError, match="38-th leading minor"):
        band_solve.cholesky_band(bad)


def test_pcg_route_solves_like_the_direct_factor():
    band, width = _helix_band()
    b = np.random.default_rng(1).normal(size=(band.shape[1], 2))
    want = la.solve(_dense(band, width), b)
    pcg = band_solve.BandSolver(band.copy(order="F"), width, 11)
    direct = band_solve.BandSolver(band.copy(order="F"), width, 11, pcg=False)
    assert pcg.method.startswith("banded PCG") and direct.method.startswith("banded Cholesky")
    got = pcg.solve(b, rtol=1e-14)
    assert np.abs(got - want).max() <= 1e-11 * np.abs(want).max()
    assert np.abs(direct.solve(b) - want).max() <= 1e-11 * np.abs(want).max()
    assert 0 < pcg.iterations <= 2 * 8  # two right-hand sides, a few iterations each
    x, product = pcg.correction(b[:, 0])  # a refinement step: to CORRECTION_RTOL, with M x
    assert np.linalg.norm(
        _dense(band, width) @ x - b[:, 0]
    ) <= band_solve.CORRECTION_RTOL * np.linalg.norm(b[:, 0])
    assert np.abs(product - _dense(band, width) @ x).max() <= 1e-12 * np.abs(b).max()


def test_pcg_that_does_not_converge_falls_back_to_the_whole_factor(monkeypatch):
    band, width = _helix_band()
    b = np.random.default_rng(2).normal(size=band.shape[1])
    want = la.solve(_dense(band, width), b)
    monkeypatch.setattr(band_solve, "MAX_ITERATIONS", 1)
    solver = band_solve.BandSolver(band.copy(order="F"), width, 11)
    assert solver.method.startswith("banded PCG")
    got = solver.solve(b)
    assert solver.method.startswith("banded Cholesky")
    assert np.abs(got - want).max() <= 1e-11 * np.abs(want).max()
    x, product = solver.correction(b)  # the band is factorised: no product to hand
    assert product is None and np.abs(x - want).max() <= 1e-11 * np.abs(want).max()


def test_straight_curve_has_no_hole_and_is_factorised_directly():
    t = np.arange(100) * 1.0
    q = np.stack([t, np.zeros_like(t), np.zeros_like(t)], 1)
    system = assemble_system(q, np.ones(100), np.ones(100, int), 1.0, tol=1e-9)
    solver = band_solve.BandSolver(system.matrix, system.width, 11)
    assert solver.method.startswith("banded Cholesky")


@pytest.mark.parametrize("spacing, pitch", [(1.0, 4.0), (1.0, 2.5), (0.8, 4.0)])
def test_solve_on_the_pcg_route_matches_dense_and_reports_a_bound_of_its_residual(spacing, pitch):
    n = 200
    q = _helix(n, spacing, pitch)
    rng = np.random.default_rng(3)
    tv, tg = rng.normal(size=(n, 3)), remove_trace(rng.normal(size=(n, 3, 3)))[0]
    order = np.ones(n, int)
    pcg = solve_momenta(q, 1.0, tv, order, tg)
    dense = solve_momenta(q, 1.0, tv, order, tg, dense=True)
    assert pcg.method.startswith("banded PCG")
    scale = np.abs(dense.momenta).max()
    assert np.abs(pcg.momenta - dense.momenta).max() <= 1e-8 * scale * max(
        1.0, dense.condition / 1e3
    )
    assert pcg.condition == pytest.approx(dense.condition, rel=0.5)
    assert pcg.residual < 100 * REFINE_BELOW
    # the residual measured independently, on a field truncated further than the solver's check
    sample = JetField(q, pcg.momenta, pcg.mu, np.ones(n), tol=1e-15).velocity_and_gradient(q)
    measured_v = np.abs(sample.velocity - tv).max() / np.abs(tv).max()
    measured_g = np.abs(remove_trace(sample.gradient)[0] - tg).max() / np.abs(tg).max()
    # reported values are bounds, up to the rounding of the field sums themselves (~1e-16 cond)
    rounding = 1e-16 * pcg.condition * 10
    assert measured_v <= pcg.velocity_residual + rounding
    assert measured_g <= pcg.gradient_residual + rounding


def test_inner_group_from_the_pairs_matches_the_assembled_band():
    from jetsolve.solve.assembly import bandwidth, inner_group, unknown_layout, upper_pairs

    n = 120
    q = _helix(n)
    layout = unknown_layout(np.ones(n, int), 3)
    pa, pb = upper_pairs(q, np.ones(n), 1e-9)
    width = bandwidth(layout, pa, pb)
    inner = inner_group(layout, pa, pb, width)
    band, band_width = _helix_band(n)
    mags = band_solve.diagonal_magnitudes(band)
    assert band_width == width and 0 < inner < width / 2
    assert mags[inner] > 0 and np.all(
        mags[inner + 1 : inner + 12] == 0
    )  # the group ends where the gap starts
    # a straight line has no gap: the whole band is one group
    t = np.arange(60) * 1.0
    line = np.stack([t, 0 * t, 0 * t], 1)
    pa, pb = upper_pairs(line, np.ones(60), 1e-9)
    line_layout = unknown_layout(np.ones(60, int), 3)
    line_width = bandwidth(line_layout, pa, pb)
    assert inner_group(line_layout, pa, pb, line_width) == line_width


def test_a_shuffled_helix_is_still_reordered_into_a_narrow_band():
    n = 150
    q = _helix(n)[np.random.default_rng(7).permutation(n)]
    system = assemble_system(q, np.ones(n), np.ones(n, int), 1.0, tol=1e-9)
    assert system.kind == "band" and not np.array_equal(system.index, np.arange(system.index.size))
    assert system.width < 0.3 * system.layout.total
