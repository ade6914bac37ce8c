"""The numba pair sums against the numpy reference of ``jet_field``, and their own machinery
(binning, tiles, the hand-written exp, threads).  The field's properties run on both backends
in ``test_jet_field.py``.

Every field comparison goes through one compiled kernel signature, so the suite
compiles it once (cached on disk afterwards).
"""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from jetsolve.field import _pair_sums as fastsum
from jetsolve.field import jet_field as field_module
from jetsolve.field.jet_field import JetField
from jetsolve.kernel.truncation import particle_mass

SCENES = [
    (dim, orders, a, per_particle_sigma)
    for dim in (2, 3)
    for orders in ("0", "1", "mixed")
    for a in (0.0, 0.5, 1.0)
    for per_particle_sigma in (False, True)
]
SCENE_IDS = [f"{d}d-{o}-a{a}-{'varsigma' if v else 'sigma'}" for d, o, a, v in SCENES]


def _particles(dim, orders, per_particle_sigma, n=40, box=2.0, seed=0):
    """Random particles with non-symmetric mu (trace kept: the sums must not assume trace-free)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-box, box, size=(n, dim))
    p = rng.normal(size=(n, dim))
    mu = rng.normal(size=(n, dim, dim))
    if orders == "0":
        mu = None
    elif orders == "mixed":
        mu[::2] = 0.0
    sigma = rng.uniform(0.3, 1.0, n) if per_particle_sigma else 0.6
    return q, p, mu, sigma


def _points(dim, m=300, box=2.5, seed=1):
    """Scattered points (per-point cell search) plus a dense cluster of 2 m points.

    The cluster fills one tile with more than MAX_TILE_POINTS points (split into
    pieces that each gather their candidates).
    """
    rng = np.random.default_rng(seed)
    scattered = rng.uniform(-box, box, size=(m, dim))
    cluster = rng.normal(scale=0.05, size=(2 * m, dim)) + scattered[0]
    return np.concatenate([scattered, cluster])


def _rel(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


@pytest.mark.parametrize("dim, orders, a, varsigma", SCENES, ids=SCENE_IDS)
def test_dense_sums_equal_numpy_reference(dim, orders, a, varsigma):
    q, p, mu, sigma = _particles(dim, orders, varsigma)
    x = _points(dim)
    fast = JetField(q, p, mu, sigma, a=a, tol=0.0, backend="numba")
    ref = JetField(q, p, mu, sigma, a=a, tol=0.0, backend="numpy")
    got, want = fast.velocity_and_gradient(x), ref.velocity_and_gradient(x)
    assert _rel(got.velocity, want.velocity) <= 1e-12
    assert _rel(got.gradient, want.gradient) <= 1e-12
    assert _rel(fast.velocity(x), want.velocity) <= 1e-12


@pytest.mark.parametrize("dim, orders, a, varsigma", SCENES, ids=SCENE_IDS)
def test_truncated_sums_equal_numpy_tree_path(dim, orders, a, varsigma, monkeypatch):
    """Same dropping rule (|x| > cutoff_ratio(tol) sigma_b) as the cKDTree path, so same sums."""
    monkeypatch.setattr(field_module, "DENSE_PAIR_LIMIT", 0)
    q, p, mu, sigma = _particles(dim, orders, varsigma, n=150, box=4.0)
    x = _points(dim, box=5.0)
    fast = JetField(q, p, mu, sigma, a=a, tol=1e-4, backend="numba").velocity_and_gradient(x)
    ref = JetField(q, p, mu, sigma, a=a, tol=1e-4, backend="numpy").velocity_and_gradient(x)
    assert _rel(fast.velocity, ref.velocity) <= 1e-12
    assert _rel(fast.gradient, ref.gradient) <= 1e-12


@pytest.mark.parametrize("dim", [2, 3])
def test_truncated_field_within_stated_bound(dim):
    rng = np.random.default_rng(3)
    n = 400 if dim == 2 else 600
    q = rng.uniform(-4, 4, size=(n, dim))
    p = rng.normal(size=(n, dim))
    mu = rng.normal(size=(n, dim, dim))
    sigma = rng.uniform(0.3, 0.8, n)
    x = np.concatenate(
        [rng.uniform(-4, 4, size=(300, dim)), rng.normal(scale=0.2, size=(200, dim))]
    )
    exact = JetField(q, p, mu, sigma, tol=0.0, backend="numpy").velocity_and_gradient(x)
    mass = particle_mass(p, mu, sigma)
    for tol in (1e-4, 1e-9):
        approx = JetField(q, p, mu, sigma, tol=tol, backend="numba").velocity_and_gradient(x)
        du = np.linalg.norm(approx.velocity - exact.velocity, axis=1)
        dg = np.linalg.norm(approx.gradient - exact.gradient, axis=(1, 2))
        assert du.max() <= tol * mass.sum()
        assert dg.max() <= tol * (mass / sigma).sum()
        if tol == 1e-4:
            assert du.max() > 0  # pairs were really dropped


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("orders", ["0", "1", "mixed"])
@pytest.mark.parametrize("tol", [0.0, 1e-4])
def test_grid_velocity_equals_numpy_reference(dim, orders, tol, monkeypatch):
    """Separable per-axis exponentials on a tensor grid (uneven, unsorted axes, several tiles)."""
    monkeypatch.setattr(field_module, "DENSE_PAIR_LIMIT", 0)
    q, p, mu, sigma = _particles(dim, orders, True, n=120, box=3.0)
    rng = np.random.default_rng(7)
    axes = [rng.uniform(-3.5, 3.5, size) for size in (9, 37, 70)[:dim]]
    got = JetField(q, p, mu, sigma, a=0.5, tol=tol, backend="numba").velocity_on_grid(axes)
    want = JetField(q, p, mu, sigma, a=0.5, tol=tol, backend="numpy").velocity_on_grid(axes)
    assert got.shape == (*(ax.size for ax in axes), dim)
    assert _rel(got, want) <= 1e-12


def test_a_2d_grid_is_the_same_from_the_field_s_kept_plane_groups_and_from_groups_binned_per_call(
    monkeypatch,
):
    q, p, mu, sigma = _particles(2, "mixed", True, n=80, box=2.0)
    f = JetField(q, p, mu, sigma, a=0.7, backend="numba")
    axes = [np.linspace(-2.0, 2.0, 11), np.linspace(-1.5, 2.5, 23)]
    binnings = []
    real_plane_groups = fastsum.plane_groups
    monkeypatch.setattr(
        fastsum, "plane_groups", lambda groups: binnings.append(1) or real_plane_groups(groups)
    )
    kept = f.velocity_on_grid(axes)
    f.velocity_on_grid([axes[0] + 0.1, axes[1]])  # a second grid (the next sampling slab)
    assert len(binnings) == 1  # binned once, kept on the field
    monkeypatch.undo()
    assert np.array_equal(fastsum.grid_velocity(f._fast_groups, axes), kept)


def test_velocity_on_grid_checks_axes():
    f = JetField(np.zeros((1, 3)), np.ones((1, 3)), backend="numba")
    with pytest.raises(ValueError, match="axes"):
        f.velocity_on_grid([np.zeros(3), np.zeros(3)])
    with pytest.raises(ValueError, match="axes"):
        fastsum.grid_velocity(f._fast_groups, [np.zeros(3), np.zeros(3), np.array([0.0, np.nan])])


def test_exp_relative_error_over_the_whole_range():
    y = np.concatenate(
        [np.linspace(0.0, 708.0, 1_000_001), np.random.default_rng(0).uniform(0.0, 40.0, 200_000)]
    )
    want = np.exp(-y)
    rel = np.abs(fastsum.exp_neg(y) - want) / want
    assert rel.max() <= fastsum.EXP_REL_ERROR
    assert fastsum.exp_neg(np.array([0.0]))[0] == 1.0


@pytest.mark.parametrize("on_grid", [False, True])
def test_gaussian_inside_the_compiled_loops(on_grid):
    """a = 0, p = e_x: u_x = exp(-s r^2) itself, through the pair loop's inlined exp.

    Allowed: the exp bound plus the rounding of s r^2 (a few ulp of y, i.e. y * 4e-16).
    """
    sigma = 0.5
    axis = np.linspace(0.0, 2.9, 64)  # y = s r^2 up to 3 * 2.9^2 / 0.25 ~ 100
    f = JetField(np.zeros((1, 3)), [[1.0, 0.0, 0.0]], None, sigma, a=0.0, tol=0.0, backend="numba")
    mesh = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), -1).reshape(-1, 3)
    u = f.velocity_on_grid([axis] * 3).reshape(-1, 3) if on_grid else f.velocity(mesh)
    y = np.einsum("mi,mi->m", mesh, mesh) / sigma**2
    want = np.exp(-y)
    assert np.all(np.abs(u[:, 0] - want) <= want * (fastsum.EXP_REL_ERROR + 4e-16 * (y + 1.0)))
    assert np.all(u[:, 1:] == 0.0)


def test_exp_underflows_to_zero_beyond_its_range():
    tail = fastsum.exp_neg(np.array([708.5, 745.0, 1e6, np.inf]))
    assert np.all(tail == 0.0)
    assert np.exp(-708.0) < 3.4e-308  # what is lost is below the smallest normal number


def test_non_finite_points_give_nan_and_leave_others_alone():
    q, p, mu, sigma = _particles(3, "mixed", True)
    x = _points(3)
    f = JetField(q, p, mu, sigma, tol=1e-9, backend="numba")
    clean = f.velocity_and_gradient(x)
    bad = x.copy()
    bad[3, 1] = np.nan
    bad[7, 0] = np.inf
    dirty = f.velocity_and_gradient(bad)
    assert np.all(np.isnan(dirty.velocity[[3, 7]])) and np.all(np.isnan(dirty.gradient[[3, 7]]))
    keep = np.setdiff1d(np.arange(len(x)), [3, 7])
    assert np.array_equal(dirty.velocity[keep], clean.velocity[keep])


def test_far_points_and_spread_out_particles(monkeypatch):
    """Two clusters 1e4 sigma apart cap the cell grid; far points see nothing."""
    monkeypatch.setattr(field_module, "DENSE_PAIR_LIMIT", 0)
    q, p, mu, sigma = _particles(3, "1", False, n=60)
    q[30:] += 1e4
    x = np.concatenate(
        [_points(3, m=100), _points(3, m=100) + 1e4, [[5e3, 5e3, 5e3], [-1e300, 0.0, 0.0]]]
    )
    fast = JetField(q, p, mu, sigma, tol=1e-9, backend="numba")
    groups = fast._fast_groups
    assert all(
        int(np.prod(g.shape)) <= max(fastsum.MIN_CELL_LIMIT, fastsum.CELLS_PER_PARTICLE * g.n)
        for g in groups
    )
    got = fast.velocity_and_gradient(x)
    want = JetField(q, p, mu, sigma, tol=1e-9, backend="numpy").velocity_and_gradient(
        x[:-1]
    )  # cKDTree overflows on 1e300
    assert _rel(got.velocity[:-1], want.velocity) <= 1e-12
    assert _rel(got.gradient[:-1], want.gradient) <= 1e-12
    assert np.all(got.velocity[-2:] == 0.0) and np.all(got.gradient[-2:] == 0.0)


def test_concurrent_calls_from_threads_agree():
    q, p, mu, sigma = _particles(3, "mixed", True, n=200, box=3.0)
    f = JetField(q, p, mu, sigma, tol=1e-9, backend="numba")
    xs = [_points(3, seed=s) for s in range(6)]
    serial = [f.velocity(x) for x in xs]
    with ThreadPoolExecutor(max_workers=3) as pool:
        threaded = list(pool.map(f.velocity, xs))
    assert all(np.array_equal(a, b) for a, b in zip(serial, threaded))


def test_auto_backend_dispatches_by_problem_size():
    q, p, mu, sigma = _particles(3, "0", False)
    auto = JetField(q, p, mu, sigma)
    assert auto.backend == "auto"
    assert not auto._use_fast(10)
    assert auto._use_fast(field_module.FAST_PAIR_LIMIT // auto.n + 1)
    assert not JetField(q, p, mu, sigma, backend="numpy")._use_fast(10**9)
    assert JetField(q, p, mu, sigma, backend="numba")._use_fast(1)


def test_bad_backend_is_named():
    with pytest.raises(ValueError, match="backend"):
        JetField([[0.0, 0.0]], [[1.0, 0.0]], backend="cuda")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(positions=np.zeros((2, 4))), "positions"),
        (dict(momenta=np.zeros((2, 2))), "momenta"),
        (dict(mu=np.zeros((2, 2, 2))), "mu"),
        (dict(radius=np.array([1.0, 0.0])), "radius"),
    ],
)
def test_bin_particles_names_bad_inputs(kwargs, message):
    args = dict(
        positions=np.zeros((2, 3)),
        momenta=np.zeros((2, 3)),
        mu=None,
        s=1.0,
        ac=1.0,
        radius=np.ones(2),
    )
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        fastsum.bin_particles(**args)


def test_evaluate_checks_points_shape():
    bins = fastsum.bin_particles(np.zeros((1, 3)), np.ones((1, 3)), None, 1.0, 1.0, np.ones(1))
    with pytest.raises(ValueError, match="points"):
        fastsum.evaluate([bins], np.zeros((4, 2)), False)


def test_kernel_threads_is_per_thread_and_restored():
    import threading

    import numba

    everyone = numba.get_num_threads()
    seen = {}

    def other():
        seen["other"] = numba.get_num_threads()

    with fastsum.kernel_threads(1):
        seen["inside"] = numba.get_num_threads()
        t = threading.Thread(target=other)
        t.start()
        t.join()
    assert seen == {"inside": 1, "other": numba.config.NUMBA_NUM_THREADS}
    assert numba.get_num_threads() == everyone
    with fastsum.kernel_threads(None):
        assert numba.get_num_threads() == everyone
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="count"), fastsum.kernel_threads(bad):
            pass


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("box, whole_table", [(2.0, True), (12.0, False)])
def test_isolated_points_sum_the_same_pairs_as_clustered_ones(dim, box, whole_table):
    """A point alone in its tile (over a compact table: one loop over it, the cutoff per pair;
    over a spread-out one: the cell rows walked) sums the same pairs as the same point in a
    tile of many (the gathered candidate list), so the two agree to rounding."""
    q, p, mu, sigma = _particles(dim, "mixed", True, n=150, box=box)
    f = JetField(q, p, mu, sigma, a=0.8, tol=1e-6, backend="numba")
    for bins in f._fast_groups:  # the loop each group's isolated points take
        assert fastsum.small_compact_table(bins.n, bins.reach, bins.cell, bins.shape) == whole_table
    axes = [np.linspace(-box, box, 7) + 0.01] * dim  # points far apart: every tile holds one
    alone = np.stack([m.ravel() for m in np.meshgrid(*axes, indexing="ij")], axis=1)
    crowd = np.concatenate([alone + 1e-9 * k for k in range(2 * fastsum.MIN_TILE_POINTS)])
    got, want = f.velocity_and_gradient(alone), f.velocity_and_gradient(crowd)
    assert _rel(got.velocity, want.velocity[: len(alone)]) <= 1e-12
    assert _rel(got.gradient, want.gradient[: len(alone)]) <= 1e-12
    exact = JetField(q, p, mu, sigma, a=0.8, tol=0.0, backend="numpy").velocity(alone)
    assert 0 < np.abs(got.velocity - exact).max() <= 1e-6 * particle_mass(p, mu, sigma).sum()
