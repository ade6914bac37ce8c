"""Velocity fields of 0-jet and 1-jet particles: evaluation of u and grad u.

Notes
-----
For particle b (position q, momentum p, matrix momentum mu, size sigma) and
x = point - q, phi = exp(-s |x|^2), s = 1/sigma^2, c = 2 s / (d - 1)::

    u_i(x) = K_ij(x) p_j - mu[j][k] d_k K_ij(x)

Contracting the closed-form derivatives of ``kernel.gaussian`` with p and mu gives
O(d^2) work per pair instead of O(d^4).  With A v = v + a c (x (x.v) - |x|^2 v),
w = mu x, v = mu^T x and t = trace(mu)::

    u      = phi B,  B = A p - a c (v + x t - 2 w) + 2 s A w
    grad_il = phi [ a c (delta_il x.p + x_i p_l - 2 x_l p_i)
                    - a c (mu_li + delta_il t - 2 mu_il)
                    + 2 s (a c (delta_il x.w + x_i w_l - 2 x_l w_i) + (A mu)_il)
                    - 2 s x_l B_i ]

Far pairs are dropped with a neighbour search (``truncation.py``); the bound on
what that drops is stated and tested there.

Two backends evaluate the same sums: plain numpy (below, the reference) and the
compiled cell-list kernels of ``_pair_sums`` (numba), which the default
``backend="auto"`` uses for problems of at least ``FAST_PAIR_LIMIT`` pairs.
With tol = 0 they agree to rounding; with tol > 0 the numba path always applies
the cutoff while the numpy path evaluates small problems densely, so they differ
by at most the truncation bound.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from jetsolve.field import _pair_sums
from jetsolve.field._arrays import particle_arrays
from jetsolve.kernel.gaussian import kernel_coefficients
from jetsolve.kernel.truncation import cutoff_ratio

__all__ = [
    "DENSE_PAIR_LIMIT",
    "FAST_PAIR_LIMIT",
    "BACKENDS",
    "FieldSample",
    "JetField",
]

# Pairs processed per vectorised block: bounds temporary memory to
# ~PAIR_BLOCK * d * d * 8 bytes * a few temporaries (tens of MB).
PAIR_BLOCK = 1 << 17
# Below this many point-particle pairs a dense evaluation beats the tree search.
DENSE_PAIR_LIMIT = 1 << 21
# From this many point-particle pairs on, backend="auto" uses the numba kernels: below it
# numpy's few vectorised calls cost about as much as the compiled call.
FAST_PAIR_LIMIT = 1 << 12
#: Accepted values of ``JetField(backend=...)``.
BACKENDS = ("auto", "numpy", "numba")


class FieldSample(NamedTuple):
    """Velocity and gradient at m points.

    Attributes
    ----------
    velocity : ndarray, shape (m, d)
    gradient : ndarray, shape (m, d, d), ``gradient[:, i, l] = du_i/dx_l``
    """

    velocity: np.ndarray
    gradient: np.ndarray


def _pair_terms(x, p, mu, s, ac, with_gradient: bool):
    """Per-pair velocity (P, d) and optionally gradient (P, d, d) contributions."""
    d = x.shape[1]
    r2 = np.einsum("pi,pi->p", x, x)
    phi = np.exp(-s * r2)
    acc = ac[:, None]

    def apply_A(vec):
        return vec + acc * (x * np.einsum("pi,pi->p", x, vec)[:, None] - r2[:, None] * vec)

    B = apply_A(p)
    if mu is not None:
        w = np.einsum("pik,pk->pi", mu, x)
        v = np.einsum("pji,pj->pi", mu, x)
        t = np.trace(mu, axis1=1, axis2=2)
        B = B - acc * (v + x * t[:, None] - 2.0 * w) + 2.0 * s[:, None] * apply_A(w)
    vel = B * phi[:, None]
    if not with_gradient:
        return vel, None

    eye = np.eye(d)
    ac3 = ac[:, None, None]
    s3 = s[:, None, None]
    xp = np.einsum("pi,pi->p", x, p)
    G = ac3 * (
        xp[:, None, None] * eye
        + x[:, :, None] * p[:, None, :]
        - 2.0 * p[:, :, None] * x[:, None, :]
    )
    if mu is not None:
        xw = np.einsum("pi,pi->p", x, w)
        A_mu = mu + ac3 * (x[:, :, None] * v[:, None, :] - r2[:, None, None] * mu)
        G = G - ac3 * (np.swapaxes(mu, 1, 2) + t[:, None, None] * eye - 2.0 * mu)
        G = G + 2.0 * s3 * (
            ac3
            * (
                xw[:, None, None] * eye
                + x[:, :, None] * w[:, None, :]
                - 2.0 * w[:, :, None] * x[:, None, :]
            )
            + A_mu
        )
    G = G - 2.0 * s3 * B[:, :, None] * x[:, None, :]
    return vel, G * phi[:, None, None]


def _readonly(arr):
    arr = np.array(arr, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class JetField:
    """The velocity field of a set of jet particles (immutable).

    Parameters
    ----------
    positions : array_like, shape (n, d)
    momenta : array_like, shape (n, d)
    mu : array_like, shape (n, d, d), optional
        Matrix momenta ``mu[b][j][k]`` (j pairs with the kernel column, k is the
        derivative index).  None means every particle is a 0-jet.
    sigma : float or array_like, shape (n,)
        Kernel size per particle (> 0).
    a : float
        Kernel blend: 1 divergence-free, 0 Gaussian.
    tol : float
        Relative truncation tolerance (see ``truncation.py``); 0 evaluates every pair.
    backend : {"auto", "numpy", "numba"}
        "numpy" is the reference implementation; "numba" the compiled kernels of
        ``_pair_sums``; "auto" picks numba for at least ``FAST_PAIR_LIMIT`` pairs,
        numpy below.
    """

    positions: np.ndarray
    momenta: np.ndarray
    mu: np.ndarray | None
    sigma: np.ndarray
    a: float
    tol: float
    backend: str

    def __init__(self, positions, momenta, mu=None, sigma=1.0, a=1.0, tol=1e-9, backend="auto"):
        q, p, mu = particle_arrays(positions, momenta, mu)
        n, d = q.shape
        sig = np.broadcast_to(np.asarray(sigma, dtype=float), (n,)) if n else np.zeros(0)
        if sig.shape != (n,):
            raise ValueError(f"sigma must be a number or have shape ({n},), got {np.shape(sigma)}")
        for name, arr in (("positions", q), ("momenta", p), ("mu", mu), ("sigma", sig)):
            if arr is not None and not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} contains NaN or Inf")
        if np.any(sig <= 0):
            raise ValueError(f"sigma must be > 0, got {float(sig.min())}")
        if not 0.0 <= float(a) <= 1.0:
            raise ValueError(f"a must be in [0, 1], got {a}")
        if not 0.0 <= float(tol) < 1.0:
            raise ValueError(f"tol must be in [0, 1), got {tol}")
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
        object.__setattr__(self, "positions", _readonly(q))
        object.__setattr__(self, "momenta", _readonly(p))
        object.__setattr__(self, "mu", None if mu is None else _readonly(mu))
        object.__setattr__(self, "sigma", _readonly(sig))
        object.__setattr__(self, "a", float(a))
        object.__setattr__(self, "tol", float(tol))
        object.__setattr__(self, "backend", backend)

    @property
    def dim(self) -> int:
        return self.positions.shape[1]

    @property
    def n(self) -> int:
        return self.positions.shape[0]

    def cutoff_radius(self) -> np.ndarray:
        """Per-particle radius beyond which contributions are dropped, shape (n,)."""
        if self.tol == 0.0:
            return np.full(self.n, np.inf)
        return self.sigma * cutoff_ratio(self.tol)

    # -- public evaluation -------------------------------------------------

    def velocity(self, points) -> np.ndarray:
        """Velocity at points of shape (m, d); returns (m, d)."""
        return self._evaluate(points, with_gradient=False)[0]

    def velocity_and_gradient(self, points) -> FieldSample:
        """Velocity (m, d) and gradient (m, d, d) at points of shape (m, d)."""
        return FieldSample(*self._evaluate(points, with_gradient=True))

    def velocity_on_grid(self, axes) -> np.ndarray:
        """Velocity at the points of ``np.meshgrid(*axes, indexing="ij")``, shape (*sizes, d).

        ``axes`` holds d 1-D coordinate arrays.  The numba backend uses the
        tensor-grid kernel of ``_pair_sums.grid_velocity`` (separable exponentials);
        the numpy backend evaluates the flattened points.
        """
        if len(axes) != self.dim:
            raise ValueError(f"axes must hold {self.dim} coordinate arrays, got {len(axes)}")
        coords = [np.asarray(ax, dtype=float) for ax in axes]
        for k, ax in enumerate(coords):
            if ax.ndim != 1:
                raise ValueError(f"axes[{k}] must be 1-D, got shape {ax.shape}")
        sizes = tuple(ax.size for ax in coords)
        m = int(np.prod(sizes))
        if (
            self.n
            and m
            and self._use_fast(m)
            and np.all([np.all(np.isfinite(ax)) for ax in coords])
        ):
            plane = self._fast_plane_groups if self.dim == 2 else None
            return _pair_sums.grid_velocity(self._fast_groups, coords, plane)
        mesh = np.meshgrid(*coords, indexing="ij")
        return self.velocity(np.stack([g.ravel() for g in mesh], axis=1)).reshape(*sizes, self.dim)

    def divergence(self, points) -> np.ndarray:
        """div u = trace(grad u) at points, shape (m,)."""
        return np.trace(self.velocity_and_gradient(points).gradient, axis1=1, axis2=2)

    def vorticity(self, points) -> np.ndarray:
        """Scalar vorticity du_y/dx - du_x/dy in 2D (m,), curl u in 3D (m, 3)."""
        g = self.velocity_and_gradient(points).gradient
        if self.dim == 2:
            return g[:, 1, 0] - g[:, 0, 1]
        return np.stack(
            [g[:, 2, 1] - g[:, 1, 2], g[:, 0, 2] - g[:, 2, 0], g[:, 1, 0] - g[:, 0, 1]], axis=1
        )

    # -- internals ---------------------------------------------------------

    def _check_points(self, points) -> np.ndarray:
        x = np.asarray(points, dtype=float)
        if x.ndim != 2 or x.shape[1] != self.dim:
            raise ValueError(f"points must have shape (m, {self.dim}), got {x.shape}")
        return x

    def _evaluate(self, points, with_gradient: bool):
        x = self._check_points(points)
        m, d = x.shape
        vel = np.zeros((m, d))
        grad = np.zeros((m, d, d)) if with_gradient else None
        if self.n == 0 or m == 0:
            return vel, grad
        if self._use_fast(m):
            return _pair_sums.evaluate(self._fast_groups, x, with_gradient)
        if self._use_dense(x):
            self._evaluate_dense(x, vel, grad)
        else:
            self._evaluate_truncated(x, vel, grad)
        return vel, grad

    def _use_fast(self, m: int) -> bool:
        if self.backend == "auto":
            return m * self.n >= FAST_PAIR_LIMIT
        return self.backend == "numba"

    @cached_property
    def _fast_plane_groups(self) -> list:
        """2D: ``_fast_groups`` as the tensor-grid kernel reads them (binned once per field,
        not once per grid: sampling calls it slab by slab)."""
        return _pair_sums.plane_groups(self._fast_groups)

    @cached_property
    def _fast_groups(self) -> tuple:
        """The particles binned for ``_pair_sums``: 0-jets and 1-jets apart (derived, cached)."""
        s, ac = self._coefficients(slice(None))
        radius = self.cutoff_radius()
        if self.mu is None:
            one = np.zeros(self.n, dtype=bool)
        else:
            one = np.any(self.mu != 0.0, axis=(1, 2))
        groups = []
        for idx, mu in ((~one, None), (one, self.mu)):
            if np.any(idx):
                groups.append(
                    _pair_sums.bin_particles(
                        self.positions[idx],
                        self.momenta[idx],
                        None if mu is None else mu[idx],
                        s[idx],
                        ac[idx],
                        radius[idx],
                    )
                )
        return tuple(groups)

    def _use_dense(self, x) -> bool:
        if self.tol == 0.0 or x.shape[0] * self.n <= DENSE_PAIR_LIMIT:
            return True
        lo = np.minimum(x.min(0), self.positions.min(0))
        hi = np.maximum(x.max(0), self.positions.max(0))
        return float(np.linalg.norm(hi - lo)) <= float(self.cutoff_radius().min())

    def _coefficients(self, idx):
        return kernel_coefficients(self.sigma[idx], self.dim, self.a)

    def _accumulate_pairs(self, x, ip, jb, vel, grad):
        """Add the contributions of pairs (point ip, particle jb) into vel/grad."""
        m = vel.shape[0]
        d = self.dim
        for start in range(0, ip.size, PAIR_BLOCK):
            i = ip[start : start + PAIR_BLOCK]
            j = jb[start : start + PAIR_BLOCK]
            s, ac = self._coefficients(j)
            mu = None if self.mu is None else self.mu[j]
            v, g = _pair_terms(
                x[i] - self.positions[j], self.momenta[j], mu, s, ac, grad is not None
            )
            for c in range(d):
                vel[:, c] += np.bincount(i, weights=v[:, c], minlength=m)
            if grad is not None:
                for r in range(d):
                    for c in range(d):
                        grad[:, r, c] += np.bincount(i, weights=g[:, r, c], minlength=m)

    def _evaluate_dense(self, x, vel, grad):
        n = self.n
        rows = max(1, PAIR_BLOCK // n)
        s_all, ac_all = self._coefficients(slice(None))
        for start in range(0, x.shape[0], rows):
            chunk = x[start : start + rows]
            k = chunk.shape[0]
            disp = (chunk[:, None, :] - self.positions[None, :, :]).reshape(k * n, -1)
            mu = (
                None
                if self.mu is None
                else np.broadcast_to(self.mu, (k, *self.mu.shape)).reshape(
                    k * n, self.dim, self.dim
                )
            )
            p = np.broadcast_to(self.momenta, (k, *self.momenta.shape)).reshape(k * n, self.dim)
            v, g = _pair_terms(disp, p, mu, np.tile(s_all, k), np.tile(ac_all, k), grad is not None)
            vel[start : start + k] += v.reshape(k, n, -1).sum(axis=1)
            if grad is not None:
                grad[start : start + k] += g.reshape(k, n, self.dim, self.dim).sum(axis=1)

    def _evaluate_truncated(self, x, vel, grad):
        radius = self.cutoff_radius()
        particle_tree = cKDTree(self.positions)
        r_max = float(radius.max())
        uniform = bool(np.all(radius == r_max))
        rows = 8192
        for start in range(0, x.shape[0], rows):
            chunk = x[start : start + rows]
            pairs = cKDTree(chunk).sparse_distance_matrix(
                particle_tree, r_max, output_type="ndarray"
            )
            ip = pairs["i"].astype(np.intp)
            jb = pairs["j"].astype(np.intp)
            if not uniform:
                keep = pairs["v"] <= radius[jb]
                ip, jb = ip[keep], jb[keep]
            sub_vel = np.zeros((chunk.shape[0], self.dim))
            sub_grad = None if grad is None else np.zeros((chunk.shape[0], self.dim, self.dim))
            self._accumulate_pairs(chunk, ip, jb, sub_vel, sub_grad)
            vel[start : start + chunk.shape[0]] += sub_vel
            if grad is not None:
                grad[start : start + chunk.shape[0]] += sub_grad
