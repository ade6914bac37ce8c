"""Shape checks of particle arrays shared by the public constructors (messages name the array)."""

from __future__ import annotations

import numpy as np

__all__ = ["particle_arrays"]


def particle_arrays(positions, momenta, mu):
    """Positions (n, d), momenta (n, d) and mu (n, d, d) or None as float arrays.

    Raises ValueError naming the array whose shape is wrong.
    """
    q = np.asarray(positions, dtype=float)
    if q.ndim != 2 or q.shape[1] not in (2, 3):
        raise ValueError(f"positions must have shape (n, 2) or (n, 3), got {q.shape}")
    n, d = q.shape
    p = np.asarray(momenta, dtype=float)
    if p.shape != (n, d):
        raise ValueError(f"momenta must have shape {(n, d)}, got {p.shape}")
    if mu is not None:
        mu = np.asarray(mu, dtype=float)
        if mu.shape != (n, d, d):
            raise ValueError(f"mu must have shape {(n, d, d)}, got {mu.shape}")
    return q, p, mu
