"""The Hamiltonian of free jet particles and the rates of change it gives.

In the conventions of ``docs/conventions.md`` (u_i = sum_b K_ij p_bj - mu_b[j][k] d_k K_ij,
grad[i][l] = du_i/dx_l) the energy is

    H = 1/2 sum_a ( p_a . u(q_a) + sum_il mu_a[i][l] grad u(q_a)[i][l] )

and the particles move by (thesis eqs. 3.10-3.13, re-derived here):

    q_a'  = u(q_a)
    p_a'  = -dH/dq_a:  p'_m = -( p_i du_i/dx_m + mu[i][l] d_m d_l u_i )  at q_a
    mu_a' = mu_a G^T - G^T mu_a,  G = grad u(q_a)   (a commutator: tr mu, tr mu^2, tr mu^3 kept)
    Q_a'  = G Q_a                                      (the particle's Jacobian)

dH/dq_a takes the whole field, the particle's own kernel included: its own terms cancel
(K is even, so its odd derivatives vanish at 0 and the even ones pair up symmetrically).
The sums here are dense over all pairs (numpy): fine for the few hundred particles a designed
shot moves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jetsolve.kernel.gaussian import kernel_jet
from jetsolve.kernel.third_derivative import kernel_third

__all__ = ["JetState", "Rates", "energy", "field_at_particles", "rates"]


@dataclass(frozen=True)
class JetState:
    """Free jet particles sharing one sigma: positions, momenta and matrix momenta."""

    q: np.ndarray  # (n, d)
    p: np.ndarray  # (n, d)
    mu: np.ndarray  # (n, d, d), zeros for 0-jets
    sigma: float
    a: float = 1.0

    def __post_init__(self):
        q, p, mu = (np.asarray(v, dtype=float) for v in (self.q, self.p, self.mu))
        n, d = q.shape
        if d not in (2, 3) or p.shape != (n, d) or mu.shape != (n, d, d):
            raise ValueError(
                f"q, p, mu must be (n, d), (n, d), (n, d, d), d 2 or 3: got "
                f"{q.shape}, {p.shape}, {mu.shape}"
            )
        if not (np.isfinite(self.sigma) and self.sigma > 0):
            raise ValueError(f"sigma must be a positive number, got {self.sigma}")
        for name, v in (("q", q), ("p", p), ("mu", mu)):
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{name} holds NaN or infinity")
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "p", p)
        object.__setattr__(self, "mu", mu)

    @property
    def n(self) -> int:
        return self.q.shape[0]

    @property
    def dim(self) -> int:
        return self.q.shape[1]


@dataclass(frozen=True)
class FieldAtParticles:
    u: np.ndarray  # (n, d)
    grad: np.ndarray  # (n, d, d): grad[a, i, l] = du_i/dx_l
    hessian: np.ndarray | None  # (n, d, d, d): hessian[a, i, l, m] = d_m d_l u_i


def field_at_particles(state: JetState, *, hessian: bool = True) -> FieldAtParticles:
    """u, grad u and (optionally) the second derivatives of u at every particle."""
    n, d = state.n, state.dim
    x = (state.q[:, None, :] - state.q[None, :, :]).reshape(n * n, d)  # pair (a, b): q_a - q_b
    jet = kernel_jet(x, state.sigma, state.a, second=True)
    shape = (n, n)
    K = jet.K.reshape(*shape, d, d)
    dK = jet.dK.reshape(*shape, d, d, d)
    ddK = jet.ddK.reshape(*shape, d, d, d, d)
    p, mu = state.p, state.mu
    u = np.einsum("abij,bj->ai", K, p) - np.einsum("abijk,bjk->ai", dK, mu)
    grad = np.einsum("abijl,bj->ail", dK, p) - np.einsum("abijkl,bjk->ail", ddK, mu)
    hess = None
    if hessian:
        dddK = kernel_third(x, state.sigma, state.a).reshape(*shape, d, d, d, d, d)
        hess = np.einsum("abijlm,bj->ailm", ddK, p) - np.einsum("abijklm,bjk->ailm", dddK, mu)
    return FieldAtParticles(u, grad, hess)


def energy(state: JetState) -> float:
    """H = 1/2 sum_a (p_a . u(q_a) + mu_a : grad u(q_a))."""
    f = field_at_particles(state, hessian=False)
    return 0.5 * float(
        np.einsum("ai,ai->", state.p, f.u) + np.einsum("ail,ail->", state.mu, f.grad)
    )


@dataclass(frozen=True)
class Rates:
    """dq/dt, dp/dt, dmu/dt and the velocity gradient at each particle (for Q' = G Q)."""

    dq: np.ndarray
    dp: np.ndarray
    dmu: np.ndarray
    grad: np.ndarray


def rates(state: JetState) -> Rates:
    """The Hamiltonian rates of change of every particle's q, p and mu."""
    f = field_at_particles(state)
    dp = -(
        np.einsum("ai,aim->am", state.p, f.grad) + np.einsum("ail,ailm->am", state.mu, f.hessian)
    )
    g_t = np.swapaxes(f.grad, 1, 2)
    dmu = state.mu @ g_t - g_t @ state.mu
    return Rates(f.u, dp, dmu, f.grad)
