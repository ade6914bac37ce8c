"""Particles as a point list (CSV or JSON) for Houdini / Maya point import.

One row per particle: position, momentum, matrix momentum ``mu[j][k]`` (row
major: ``mu_jk``) and sigma.  Columns in 3D: ``x, y, z, px, py, pz, mu_00 ...
mu_22, sigma``; in 2D ``x, y, px, py, mu_00, mu_01, mu_10, mu_11, sigma``.

A host preset maps a 3D particle set so that it makes the mapped field: with R
the preset's signed permutation and s its length scale, ``q' = s R q``,
``p' = R p``, ``mu' = s R mu R^T``, ``sigma' = s sigma`` (the kernel depends on
x / sigma only, and each mu term carries one derivative).
"""

from __future__ import annotations

import json
from typing import NamedTuple

import numpy as np

from jetsolve.formats.axes import AxisPreset

__all__ = [
    "ParticleTable",
    "particle_table",
    "column_names",
    "write_particles_csv",
    "write_particles_json",
]


class ParticleTable(NamedTuple):
    """positions (n, d), momenta (n, d), mu (n, d, d), sigma (n,)."""

    positions: np.ndarray
    momenta: np.ndarray
    mu: np.ndarray
    sigma: np.ndarray


def particle_table(field, preset: AxisPreset | None = None) -> ParticleTable:
    """The particles of a :class:`~jetsolve.field.jet_field.JetField`, mapped to a host preset."""
    q = np.asarray(field.positions, dtype=float)
    n, d = q.shape
    p = np.asarray(field.momenta, dtype=float)
    mu = np.zeros((n, d, d)) if field.mu is None else np.asarray(field.mu, dtype=float)
    sigma = np.asarray(field.sigma, dtype=float)
    if preset is None or preset.is_identity:
        return ParticleTable(q, p, mu, sigma)
    if d != 3:
        raise ValueError(
            f"preset {preset.name!r} needs a 3D scene: a 2D particle set has no host mapping"
        )
    r, s = preset.matrix, preset.scale
    return ParticleTable(s * q @ r.T, p @ r.T, s * np.einsum("ij,njk,lk->nil", r, mu, r), s * sigma)


def column_names(d: int) -> list[str]:
    """CSV header for dimension d."""
    axes = "xyz"[:d]
    return [
        *axes,
        *(f"p{a}" for a in axes),
        *(f"mu_{j}{k}" for j in range(d) for k in range(d)),
        "sigma",
    ]


def _rows(table: ParticleTable) -> np.ndarray:
    n, d = table.positions.shape
    return np.hstack(
        [table.positions, table.momenta, table.mu.reshape(n, d * d), table.sigma[:, None]]
    )


def write_particles_csv(path, table: ParticleTable) -> None:
    """One header line, then one line per particle (17-digit floats)."""
    d = table.positions.shape[1]
    rows = _rows(table)
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write(",".join(column_names(d)) + "\n")
        for row in rows:
            fh.write(",".join(f"{x:.17g}" for x in row) + "\n")


def write_particles_json(path, table: ParticleTable) -> None:
    """``{"dim": d, "particles": [{"position", "momentum", "mu", "sigma"}, ...]}``."""
    d = table.positions.shape[1]
    doc = {
        "dim": d,
        "particles": [
            {"position": q.tolist(), "momentum": p.tolist(), "mu": m.tolist(), "sigma": float(s)}
            for q, p, m, s in zip(table.positions, table.momenta, table.mu, table.sigma)
        ],
    }
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(doc, fh, indent=1)
