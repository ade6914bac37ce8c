"""The compiled assembly (``_assembly_compiled``) against the numpy reference of ``assembly``.

The reference builds every block from the full ``kernel_jet`` tensors (K, dK, the
81-number ddK) and einsum contractions with the sl_d basis; the compiled kernel uses
the analytically contracted forms.  They must agree to rounding: 1e-13 of the
largest entry.
"""

import numpy as np
import pytest

from jetsolve.solve import _assembly_compiled as fast_assembly
from jetsolve.solve.assembly import (
    assemble,
    assemble_system,
    band_column_norms,
    bandwidth,
    unknown_layout,
    upper_pairs,
)
from tests.jetsolve.configs import CONFIG_IDS, CONFIGS

RTOL = 1e-13
BLENDS = (1.0, 0.5, 0.0)
backends = pytest.mark.parametrize("backend", ["numpy", "numba"])


def _rel(got, want):
    return np.abs(got - want).max() / np.abs(want).max()


def _coo_dense(coo):
    """COO to dense, failing on a duplicated entry (the forms promise each entry once)."""
    flat = coo.row.astype(np.int64) * coo.shape[1] + coo.col
    assert np.unique(flat).size == flat.size
    return coo.toarray()


def _band_dense(system):
    """The problem-order dense matrix held by a band system (mirrored upper band, un-permuted)."""
    band, w = system.matrix, system.width
    n = band.shape[1]
    m = np.zeros((n, n))
    for k in range(w + 1):
        j = np.arange(w - k, n)
        m[j - w + k, j] = band[k, j]
    m = np.triu(m) + np.triu(m, 1).T
    out = np.empty_like(m)
    out[np.ix_(system.index, system.index)] = m
    return out


def _helix(n, spacing=1.0):
    t = np.arange(n) * spacing / np.hypot(4.0, 4.0 / (2 * np.pi))
    return np.stack([4 * np.cos(t), 4 * np.sin(t), 4.0 / (2 * np.pi) * t], 1)


@pytest.mark.parametrize("a", BLENDS)
@pytest.mark.parametrize("cfg", CONFIGS, ids=CONFIG_IDS)
def test_dense_matrix_equals_the_numpy_reference(cfg, a):
    q, _, _, sigma, order = cfg.particles(seed=3)
    want, layout = assemble(q, sigma, order, a, dense=True)
    got = fast_assembly.dense_matrix(
        q, sigma, order, a, layout.offsets, layout.sizes, layout.total, not cfg.per_particle_sigma
    )
    assert _rel(got, want) <= RTOL


@pytest.mark.parametrize("a", BLENDS)
@pytest.mark.parametrize("cfg", CONFIGS, ids=CONFIG_IDS)
def test_truncated_coo_equals_the_numpy_reference(cfg, a):
    # a wider box than the configs' own, so that the cutoff drops pairs (checked below)
    q, _, _, sigma, order = cfg.particles(seed=4)
    q = q * 4.0
    tol = 1e-6
    want = assemble(q, sigma, order, a, tol=tol, dense=False)[0]
    system = assemble_system(q, sigma, order, a, tol=tol, banded=False, backend="numba")
    assert system.kind == "sparse"
    assert system.matrix.nnz == want.nnz < system.layout.total**2
    assert _rel(_coo_dense(system.matrix), _coo_dense(want)) <= RTOL


@backends
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("orders", ["1", "mixed"])
def test_band_form_holds_the_truncated_matrix(dim, orders, backend):
    n = 200 if dim == 3 else 60  # a band narrower than a quarter of the unknowns
    q = _helix(n) if dim == 3 else np.stack([np.arange(n) * 1.0, np.sin(np.arange(n))], 1)
    order = np.ones(n, int) if orders == "1" else np.arange(n) % 2
    sigma = np.full(n, 1.0)
    reference = _coo_dense(assemble(q, sigma, order, 1.0, tol=1e-9, dense=False)[0])
    system = assemble_system(q, sigma, order, 1.0, tol=1e-9, backend=backend)
    assert system.kind == "band"
    assert system.matrix.shape == (system.width + 1, system.layout.total)
    assert _rel(_band_dense(system), reference) <= RTOL


@backends
def test_band_of_a_shuffled_curve_uses_the_reverse_cuthill_mckee_order(backend):
    n = 300
    q = _helix(n)
    shuffle = np.random.default_rng(0).permutation(n)
    q = q[shuffle]
    order, sigma = np.ones(n, int), np.full(n, 1.0)
    layout = unknown_layout(order, 3)
    pa, pb = upper_pairs(q, sigma, 1e-9)
    given = bandwidth(layout, pa, pb)
    system = assemble_system(q, sigma, order, 1.0, tol=1e-9, backend=backend)
    assert system.kind == "band" and system.width < given / 3
    assert not np.array_equal(system.index, np.arange(layout.total))
    reference = _coo_dense(assemble(q, sigma, order, 1.0, tol=1e-9, dense=False)[0])
    assert _rel(_band_dense(system), reference) <= RTOL


@backends
def test_wide_band_and_per_particle_sigma_fall_back_to_the_sparse_form(backend):
    rng = np.random.default_rng(1)
    q = rng.uniform(0, 6, size=(150, 3))  # a cloud: no narrow band in any order
    order = np.ones(150, int)
    assert assemble_system(q, np.full(150, 1.0), order, tol=1e-9, backend=backend).kind == "sparse"
    q = _helix(80)
    varsigma = np.linspace(0.8, 1.2, 80)
    assert (
        assemble_system(q, varsigma, np.ones(80, int), tol=1e-9, backend=backend).kind == "sparse"
    )


def test_band_column_norms_are_the_dense_column_sums():
    q = _helix(200)
    sigma, order = np.full(200, 1.0), np.arange(200) % 2
    fast = assemble_system(q, sigma, order, tol=1e-9, backend="numba")
    ref = assemble_system(q, sigma, order, tol=1e-9, backend="numpy")
    assert fast.kind == ref.kind == "band" and ref.column_norms is None
    want = np.abs(_band_dense(fast)[np.ix_(fast.index, fast.index)]).sum(
        axis=0
    )  # the band's own order
    assert np.allclose(fast.column_norms, want, rtol=1e-13, atol=0)  # summed while filling the band
    assert np.allclose(
        band_column_norms(ref.matrix), want, rtol=1e-13, atol=0
    )  # numpy, from the band


def test_bandwidth_counts_unknowns_of_mixed_orders():
    layout = unknown_layout(np.array([1, 0, 1, 0]), 3)  # sizes 11, 3, 11, 3; offsets 0, 11, 14, 25
    assert bandwidth(layout, np.array([0]), np.array([2])) == 24  # rows 0.. against columns ..24
    assert bandwidth(layout, np.array([3]), np.array([1])) == 16  # rows 11.. against columns ..27
    assert (
        bandwidth(layout, np.array([], int), np.array([], int)) == 10
    )  # the diagonal blocks alone


def test_unknown_backend_is_refused_by_name():
    with pytest.raises(ValueError, match="backend"):
        assemble_system(np.zeros((1, 2)), np.ones(1), np.zeros(1, int), backend="fortran")
