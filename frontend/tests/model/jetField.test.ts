import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import {
  cutoffRatio,
  DEFAULT_TOL,
  type FieldParticle,
  JetField,
  particleMass,
} from '../../src/model/jetField';

interface FixtureCase {
  name: string;
  dim: 2 | 3;
  a: number;
  particles: FieldParticle[];
  points: number[][];
  velocity: number[][];
  gradient: number[][][];
}

// written by scripts/gen_field_fixture.py from jetsolve.JetField (kept current by
// backend/tests/test_field_fixture.py)
const fixture = JSON.parse(
  readFileSync(new URL('../../../shared/fixtures/field-reference.json', import.meta.url), 'utf8'),
) as { cases: FixtureCase[] };

const norm = (v: ArrayLike<number>) => Math.hypot(...Array.from(v));
const diff = (a: ArrayLike<number>, b: ArrayLike<number>) =>
  norm(Array.from(a, (x, i) => x - b[i]));

describe('JetField against jetsolve (shared/fixtures/field-reference.json)', () => {
  it('covers 2D and 3D, a = 0, 1 and blends', () => {
    expect(new Set(fixture.cases.map((c) => c.dim))).toEqual(new Set([2, 3]));
    expect(fixture.cases.some((c) => c.a > 0 && c.a < 1)).toBe(true);
  });

  for (const c of fixture.cases) {
    it(`${c.name}: velocity and gradient within 1e-9 relative (every pair summed)`, () => {
      const field = new JetField(c.particles, { dim: c.dim, a: c.a, tol: 0 });
      // relative to the point's own value, floored at 1e-3 of the case's largest (points far from
      // every particle)
      const vScale = Math.max(...c.velocity.map(norm));
      const gScale = Math.max(...c.gradient.map((g) => norm(g.flat())));
      c.points.forEach((x, m) => {
        const { velocity, gradient } = field.sample(x);
        expect(
          diff(velocity, c.velocity[m]) / Math.max(norm(c.velocity[m]), 1e-3 * vScale),
        ).toBeLessThan(1e-9);
        expect(
          diff(gradient, c.gradient[m].flat()) /
            Math.max(norm(c.gradient[m].flat()), 1e-3 * gScale),
        ).toBeLessThan(1e-9);
        expect(diff(field.velocityAt(x), c.velocity[m])).toBeLessThan(1e-12 * vScale);
      });
    });

    it(`${c.name}: truncated at the default tol, within the stated bound tol * sum(m_b)`, () => {
      const exact = new JetField(c.particles, { dim: c.dim, a: c.a, tol: 0 });
      const cut = new JetField(c.particles, { dim: c.dim, a: c.a });
      expect(cut.cutoff).toBeCloseTo(5.46, 2);
      // put the particles far apart so the cutoff actually drops pairs
      const spread = c.particles.map((p, b) => ({
        ...p,
        position: p.position.map((x, i) => x + (i === 0 ? 4 * b : 0)),
      }));
      const exactFar = new JetField(spread, { dim: c.dim, a: c.a, tol: 0 });
      const cutFar = new JetField(spread, { dim: c.dim, a: c.a });
      const mass = spread.reduce((sum, p) => sum + particleMass(p), 0);
      const massOverSigma = spread.reduce((sum, p) => sum + particleMass(p) / p.sigma, 0);
      let dropped = false;
      for (const x of c.points) {
        expect(diff(cut.velocityAt(x), exact.velocityAt(x))).toBeLessThanOrEqual(
          DEFAULT_TOL * mass,
        );
        const a = exactFar.sample(x);
        const b = cutFar.sample(x);
        dropped ||= diff(a.velocity, b.velocity) > 0;
        expect(diff(a.velocity, b.velocity)).toBeLessThanOrEqual(DEFAULT_TOL * mass);
        expect(diff(a.gradient, b.gradient)).toBeLessThanOrEqual(DEFAULT_TOL * massOverSigma);
      }
      expect(dropped).toBe(true);
    });
  }
});

describe('JetField properties', () => {
  const jet2: FieldParticle = {
    position: [0.2, -0.1],
    sigma: 0.7,
    momentum: [0.3, -0.5],
    mu: [
      [0.4, -1.1],
      [0.6, -0.4],
    ],
  };
  const jet3: FieldParticle = {
    position: [0.1, 0.2, -0.3],
    sigma: 0.8,
    momentum: [0.3, -0.5, 0.2],
    mu: [
      [0.4, -1.1, 0.2],
      [0.6, -0.1, 0.3],
      [-0.2, 0.5, -0.3],
    ],
  };

  it('a lone 0-jet has u(q) = p (K(0) = I) for any a', () => {
    for (const a of [0, 0.5, 1])
      expect(
        Array.from(
          new JetField([{ position: [1, 2, 3], sigma: 0.5, momentum: [0.1, -0.2, 0.3] }], {
            dim: 3,
            a,
          }).velocityAt([1, 2, 3]),
        ),
      ).toEqual([0.1, -0.2, 0.3]);
  });

  it('a lone trace-free 1-jet has grad u(q) = 2s(3mu - mu^T) in 2D and s(4mu - mu^T) in 3D ' +
      '(conventions.md)', () => {
    const mu2 = [
      [0.4, -1.1],
      [0.6, -0.4],
    ];
    const s2 = 1 / 0.49;
    const g2 = new JetField([{ ...jet2, momentum: [0, 0] }], { dim: 2, a: 1, tol: 0 }).sample(
      jet2.position,
    ).gradient;
    mu2.forEach((row, i) =>
      row.forEach((m, l) => expect(g2[i * 2 + l]).toBeCloseTo(2 * s2 * (3 * m - mu2[l][i]), 12)),
    );
    const mu3 = [
      [0.4, -1.1, 0.2],
      [0.6, -0.1, 0.3],
      [-0.2, 0.5, -0.3],
    ];
    const s3 = 1 / 0.64;
    const g3 = new JetField([{ ...jet3, momentum: [0, 0, 0] }], { dim: 3, a: 1, tol: 0 }).sample(
      jet3.position,
    ).gradient;
    mu3.forEach((row, i) =>
      row.forEach((m, l) => expect(g3[i * 3 + l]).toBeCloseTo(s3 * (4 * m - mu3[l][i]), 12)),
    );
  });

  it('2D spin mu = [[0,-1],[1,0]] turns the fluid counter-clockwise', () => {
    const field = new JetField(
      [
        {
          position: [0, 0],
          sigma: 1,
          momentum: [0, 0],
          mu: [
            [0, -1],
            [1, 0],
          ],
        },
      ],
      { dim: 2, a: 1 },
    );
    const [ux, uy] = field.velocityAt([0.5, 0]);
    expect(uy).toBeGreaterThan(0);
    expect(Math.abs(ux)).toBeLessThan(1e-12);
  });

  for (const [dim, particle] of [
    [2, jet2],
    [3, jet3],
  ] as const) {
    it(`${dim}D: div u ~ 0 at a = 1, and the gradient matches central differences`, () => {
      const other: FieldParticle = {
        position: particle.position.map((x) => x + 0.6),
        sigma: 0.5,
        momentum: particle.position.map(() => 0.7),
      };
      const field = new JetField([particle, other], { dim, a: 1, tol: 0 });
      const x = particle.position.map((c, i) => c + 0.3 - 0.1 * i);
      const { gradient } = field.sample(x);
      const scale = norm(gradient);
      let trace = 0;
      for (let i = 0; i < dim; i++) trace += gradient[i * dim + i];
      expect(Math.abs(trace)).toBeLessThan(1e-12 * scale);
      const h = 1e-5 * 0.5;
      for (let l = 0; l < dim; l++) {
        const plus = field.velocityAt(x.map((c, k) => (k === l ? c + h : c)));
        const minus = field.velocityAt(x.map((c, k) => (k === l ? c - h : c)));
        for (let i = 0; i < dim; i++)
          expect(Math.abs((plus[i] - minus[i]) / (2 * h) - gradient[i * dim + l])).toBeLessThan(
            1e-7 * scale,
          );
      }
    });
  }

  it('velocities() evaluates packed points like velocityAt', () => {
    const field = new JetField([jet2], { dim: 2, a: 1 });
    const packed = field.velocities([0, 0, 1, 1]);
    expect(Array.from(packed.subarray(2, 4))).toEqual(Array.from(field.velocityAt([1, 1])));
  });

  it('cutoffRatio matches truncation.py (5.457 sigma at 1e-9) and grows as tol shrinks', () => {
    // values of jetsolve.truncation.cutoff_ratio
    expect(cutoffRatio(1e-9)).toBeCloseTo(5.45653398, 8);
    expect(cutoffRatio(1e-14)).toBeCloseTo(6.47456732, 8);
    expect(cutoffRatio(1e-14)).toBeGreaterThan(cutoffRatio(1e-9));
    expect(() => cutoffRatio(0)).toThrow(/tol must be in \(0, 1\)/);
  });

  it('refuses bad input with the field named', () => {
    expect(
      () => new JetField([{ position: [0, 0], sigma: 0, momentum: [1, 0] }], { dim: 2, a: 1 }),
    ).toThrow(/particles\[0\]\.sigma must be > 0/);
    expect(() => new JetField([{ position: [0, 0], sigma: 1 }], { dim: 2, a: 1 })).toThrow(
      /particles\[0\]\.momentum is missing/,
    );
    expect(
      () => new JetField([{ position: [0, 0, 0], sigma: 1, momentum: [1, 0] }], { dim: 2, a: 1 }),
    ).toThrow(/particles\[0\]\.position must be 2 finite numbers/);
    expect(() => new JetField([], { dim: 2, a: 2 })).toThrow(/a must be in \[0, 1\]/);
    expect(() => new JetField([], { dim: 4 as 2, a: 1 })).toThrow(/dim must be 2 or 3/);
  });
});
