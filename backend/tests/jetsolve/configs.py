"""One list of particle configurations that every field/solve property test runs over."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Config:
    name: str
    dim: int
    n: int
    orders: str  # "0", "1" or "mixed"
    per_particle_sigma: bool
    a: float = 1.0

    def particles(self, seed: int = 0):
        """Random positions, momenta, non-symmetric trace-free mu, sigma and orders."""
        rng = np.random.default_rng(seed)
        d, n = self.dim, self.n
        q = rng.uniform(-1.5, 1.5, size=(n, d))
        p = rng.normal(size=(n, d))
        mu = rng.normal(size=(n, d, d))
        mu -= np.trace(mu, axis1=1, axis2=2)[:, None, None] / d * np.eye(d)
        order = {"0": np.zeros(n, int), "1": np.ones(n, int), "mixed": np.arange(n) % 2}[
            self.orders
        ]
        mu[order == 0] = 0.0
        sigma = rng.uniform(0.4, 1.2, size=n) if self.per_particle_sigma else np.full(n, 0.7)
        return q, p, mu, sigma, order


CONFIGS = [
    Config(f"{d}d-{o}-{'varsigma' if v else 'sigma'}", d, 7, o, v)
    for d in (2, 3)
    for o in ("0", "1", "mixed")
    for v in (False, True)
]
CONFIG_IDS = [c.name for c in CONFIGS]
