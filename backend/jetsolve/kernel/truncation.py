"""The kernel truncation radius and the error bound it guarantees.

Notes
-----
For a particle b at distance r = rho * sigma_b from a point, with mass
m_b = |p_b| + ||mu_b||_F / sigma_b, the closed forms of ``field.jet_field`` and
a c <= 2 s give (Frobenius norms, any a in [0, 1], d <= 3)::

    |u_b|      <= exp(-rho^2) P_u(rho) m_b
    |grad u_b| <= exp(-rho^2) P_g(rho) m_b / sigma_b

    P_u = max(1 + 2 rho^2, 2 (4 + sqrt 3) rho + 4 rho^3)
    P_g = 2 (3 + sqrt 3) rho + 14 + (4 + 4 (3 + sqrt 3)) rho^2 + 2 rho P_u

Dropping every pair beyond rho_c = ``cutoff_ratio(tol)``, where
exp(-rho_c^2) max(P_u, P_g) = tol (decreasing beyond rho = 2), therefore bounds
the error at any point by ``tol * sum(m_b)`` for the velocity and
``tol * sum(m_b / sigma_b)`` for the gradient, the sums over dropped particles.
For tol = 1e-9 this is rho_c ~ 5.5.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

__all__ = ["velocity_envelope", "gradient_envelope", "pair_bound", "cutoff_ratio", "particle_mass"]

_C1 = 3.0 + np.sqrt(3.0)


def velocity_envelope(rho):
    """P_u(rho): per-pair velocity bound factor (see module notes)."""
    rho = np.asarray(rho, dtype=float)
    return np.maximum(1.0 + 2.0 * rho**2, 2.0 * (_C1 + 1.0) * rho + 4.0 * rho**3)


def gradient_envelope(rho):
    """P_g(rho): per-pair gradient bound factor, in units of m_b / sigma_b."""
    rho = np.asarray(rho, dtype=float)
    return 2.0 * _C1 * rho + 14.0 + (4.0 + 4.0 * _C1) * rho**2 + 2.0 * rho * velocity_envelope(rho)


def pair_bound(rho):
    """exp(-rho^2) max(P_u, P_g): bound of one pair's contribution per unit mass."""
    rho = np.asarray(rho, dtype=float)
    return np.exp(-rho * rho) * np.maximum(velocity_envelope(rho), gradient_envelope(rho))


@lru_cache(maxsize=32)
def cutoff_ratio(tol: float) -> float:
    """Smallest rho_c >= 2 with ``pair_bound(rho) <= tol`` for all rho >= rho_c."""
    if not 0.0 < tol < 1.0:
        raise ValueError(f"tol must be in (0, 1), got {tol}")

    def f(rho):
        envelope = max(float(velocity_envelope(rho)), float(gradient_envelope(rho)))
        return -rho * rho + np.log(envelope) - np.log(tol)

    if f(2.0) <= 0.0:
        return 2.0
    return float(brentq(f, 2.0, 40.0, xtol=1e-10))


def particle_mass(momenta, mu, sigma) -> np.ndarray:
    """m_b = |p_b| + ||mu_b||_F / sigma_b, shape (n,)."""
    m = np.linalg.norm(np.asarray(momenta, float), axis=1)
    if mu is not None:
        m = m + np.linalg.norm(np.asarray(mu, float), axis=(1, 2)) / np.asarray(sigma, float)
    return m
