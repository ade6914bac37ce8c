"""The "combined" gradient mode of thesis Algorithm 4: gradient targets on top of a first solve."""

from __future__ import annotations

import numpy as np

from jetsolve.solve.momenta import solve_momenta
from jetsolve.solve.residual import combined_field

__all__ = ["relative_gradient_targets"]


def relative_gradient_targets(
    positions,
    sigma,
    target_velocity,
    templates,
    relative_mask,
    *,
    a=1.0,
    background=None,
    ridge=0.0,
    tol=1e-9,
):
    """Gradient targets for the "combined" mode of thesis Algorithm 4.

    For particles in ``relative_mask`` the target gradient is the gradient that
    the velocity-only solution (all constrained particles as 0-jets) already has
    at the particle, plus the template; elsewhere the template itself (absolute).

    Returns
    -------
    ndarray, shape (n, d, d)
    """
    templates = np.asarray(templates, dtype=float)
    relative_mask = np.asarray(relative_mask, dtype=bool)
    if not relative_mask.any():
        return templates
    q = np.asarray(positions, dtype=float)
    velocity_only = solve_momenta(
        q, sigma, target_velocity, a=a, background=background, ridge=ridge, tol=tol
    )
    n, d = q.shape
    field = combined_field(
        q,
        velocity_only.momenta,
        np.zeros((n, d, d)),
        np.broadcast_to(np.asarray(sigma, float), (n,)),
        a,
        tol,
        background,
    )
    base = field.velocity_and_gradient(q).gradient
    return np.where(relative_mask[:, None, None], base + templates, templates)
