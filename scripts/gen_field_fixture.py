"""Write shared/fixtures/field-reference.json: jet particles, sample points and the velocity and
gradient that jetsolve.JetField (numpy reference backend, every pair summed) gives there.

The browser's evaluator (frontend/src/model/jetField.ts) is tested against this file
(frontend/tests/model/jetField.test.ts); backend/tests/test_field_fixture.py regenerates it in
memory and fails when the committed file no longer matches jetsolve.

    .venv/bin/python scripts/gen_field_fixture.py [--check]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FIXTURE = ROOT / "shared" / "fixtures" / "field-reference.json"
sys.path.insert(0, str(ROOT / "backend"))

from jetsolve import JetField  # noqa: E402  (after the path to the backend is set)

# (name, dim, a, particle count, seed): mixed orders, per-particle sigma, non-symmetric mu
CASES = (
    ("2d-divergence-free", 2, 1.0, 5, 1),
    ("2d-blend-a0.4", 2, 0.4, 4, 2),
    ("2d-gaussian", 2, 0.0, 3, 3),
    ("3d-divergence-free", 3, 1.0, 5, 4),
    ("3d-blend-a0.7", 3, 0.7, 4, 5),
)
POINTS_PER_CASE = 9


def _round(x) -> list:
    # 12 significant digits in the inputs, so the file reads well; outputs keep every digit
    return np.vectorize(lambda v: float(f"{v:.12g}"))(np.asarray(x, float)).tolist()


def make_case(name: str, dim: int, a: float, n: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    positions = _round(rng.uniform(-1.5, 1.5, (n, dim)))
    sigma = _round(rng.uniform(0.4, 1.1, n))
    momenta = _round(rng.normal(0.0, 1.0, (n, dim)))
    particles = []
    mu_all = np.zeros((n, dim, dim))
    for b in range(n):
        particle = {"position": positions[b], "sigma": sigma[b], "momentum": momenta[b]}
        if b % 2 == 0:  # every other particle a 1-jet with a non-symmetric, trace-free mu
            mu = rng.normal(0.0, 1.0, (dim, dim))
            mu = 0.5 * (mu + mu.T) - np.trace(mu) / dim * np.eye(dim)
            # a spin part on top of the symmetric part: mu and mu^T give different fields
            mu[0, 1] += 0.8
            mu[1, 0] -= 0.8
            mu = np.asarray(_round(mu))
            mu_all[b] = mu
            particle["mu"] = mu.tolist()
        particles.append(particle)
    # points near and between the particles, and one on a particle
    points = rng.uniform(-2.5, 2.5, (POINTS_PER_CASE - 1, dim))
    points = np.vstack([points, np.asarray(positions[0])])
    points = np.asarray(_round(points))
    field = JetField(positions, momenta, mu_all, sigma=sigma, a=a, tol=0.0, backend="numpy")
    sample = field.velocity_and_gradient(points)
    return {
        "name": name,
        "dim": dim,
        "a": a,
        "particles": particles,
        "points": points.tolist(),
        "velocity": sample.velocity.tolist(),
        "gradient": sample.gradient.tolist(),
    }


def build() -> dict:
    return {
        "description": "Reference velocities and gradients from jetsolve.JetField "
        "(numpy backend, tol=0: every pair). "
        "gradient[m][i][l] = du_i/dx_l; mu[j][k] as in docs/conventions.md. "
        "Written by scripts/gen_field_fixture.py.",
        "cases": [make_case(*case) for case in CASES],
    }


#: Outputs may move in their last bits between machines (BLAS kernels, summation order).
OUTPUT_RTOL = 1e-13


def matches(committed: dict, fresh: dict) -> bool:
    """Same cases and inputs; velocities and gradients equal to rounding."""
    if [c["name"] for c in committed["cases"]] != [c["name"] for c in fresh["cases"]]:
        return False
    for old, new in zip(committed["cases"], fresh["cases"], strict=True):
        if any(old[key] != new[key] for key in ("dim", "a", "particles", "points")):
            return False
        for key in ("velocity", "gradient"):
            want, got = np.asarray(new[key]), np.asarray(old[key])
            if got.shape != want.shape:
                return False
            if np.abs(got - want).max() > OUTPUT_RTOL * np.abs(want).max():
                return False
    return True


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--check", action="store_true", help="exit 1 if the committed file differs beyond rounding"
    )
    args = parser.parse_args(argv)
    fresh = build()
    if args.check:
        same = FIXTURE.exists() and matches(json.loads(FIXTURE.read_text()), fresh)
        print(
            "up to date" if same else f"{FIXTURE} is out of date: run scripts/gen_field_fixture.py"
        )
        return 0 if same else 1
    FIXTURE.parent.mkdir(parents=True, exist_ok=True)
    FIXTURE.write_text(json.dumps(fresh, indent=1) + "\n")
    print(f"wrote {FIXTURE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
