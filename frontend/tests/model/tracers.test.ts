import { describe, expect, it } from 'vitest';
import { JetField } from '../../src/model/jetField';
import {
  RK_TABLEAUS,
  seededRandom,
  TracerSwarm,
  type VelocityField,
} from '../../src/model/tracers';

/** Solid rotation u = (-y, x): exact orbits are circles, the period 2 pi. */
const rotation: VelocityField = {
  dim: 2,
  velocityAt(x, out) {
    out[0] = -x[1];
    out[1] = x[0];
    return out;
  },
};

const uniform = (v: number[]): VelocityField => ({
  dim: v.length as 2 | 3,
  velocityAt(_x, out) {
    out.set(v);
    return out;
  },
});

const box = { min: [-2, -2], max: [2, 2] };

describe('Runge-Kutta tableaus', () => {
  for (const [name, t] of Object.entries(RK_TABLEAUS)) {
    it(`${name}: weights sum to 1 and c_i = sum_j a_ij`, () => {
      expect(t.b.reduce((a, b) => a + b, 0)).toBeCloseTo(1, 15);
      t.a.forEach((row, i) => expect(row.reduce((a, b) => a + b, 0)).toBeCloseTo(t.c[i], 15));
    });
  }
});

describe('TracerSwarm', () => {
  it('RK4 keeps a solid-rotation orbit on its circle (error ~ dt^4) and RK2 less well', () => {
    const errors: Record<string, number> = {};
    for (const method of ['rk2', 'rk4'] as const) {
      const swarm = new TracerSwarm({
        dim: 2,
        bounds: box,
        count: 1,
        method,
        lifetime: [100, 100],
      });
      swarm.positions.set([1, 0]);
      swarm.ages[0] = 0;
      const dt = 0.05;
      const steps = Math.round((2 * Math.PI) / dt);
      for (let k = 0; k < steps; k++) swarm.step(rotation, dt);
      errors[method] = Math.abs(Math.hypot(swarm.positions[0], swarm.positions[1]) - 1);
      expect(swarm.respawned).toBe(0);
    }
    expect(errors.rk4).toBeLessThan(1e-6);
    expect(errors.rk2).toBeGreaterThan(100 * errors.rk4);
    expect(errors.rk2).toBeLessThan(1e-2);
  });

  it('moves every tracer by u dt in a uniform field', () => {
    const swarm = new TracerSwarm({
      dim: 3,
      bounds: { min: [-5, -5, -5], max: [5, 5, 5] },
      count: 20,
      lifetime: [100, 100],
    });
    swarm.positions.forEach((x, i) => (swarm.positions[i] = 0.5 * x)); // well inside: none leaves
    const before = Array.from(swarm.positions);
    swarm.ages.fill(0);
    swarm.step(uniform([0.1, -0.2, 0.3]), 0.5);
    const moved = Array.from(swarm.positions).map((x, i) => x - before[i]);
    for (let k = 0; k < 20; k++) {
      expect(moved[3 * k]).toBeCloseTo(0.05, 12);
      expect(moved[3 * k + 1]).toBeCloseTo(-0.1, 12);
      expect(moved[3 * k + 2]).toBeCloseTo(0.15, 12);
    }
    expect(swarm.speeds[0]).toBeCloseTo(Math.hypot(0.1, 0.2, 0.3), 12);
    expect(swarm.respawned).toBe(0);
  });

  it('respawns inside the box the tracers that leave it', () => {
    const swarm = new TracerSwarm({
      dim: 2,
      bounds: box,
      count: 50,
      lifetime: [100, 100],
      seed: 3,
    });
    for (let k = 0; k < 40; k++) swarm.step(uniform([1, 0]), 0.1);
    expect(swarm.respawned).toBeGreaterThan(0);
    for (let k = 0; k < 50; k++) expect(swarm.inside(k)).toBe(true);
  });

  it('respawns tracers that outlive their lifetime, aged by elapsed time not field time', () => {
    const swarm = new TracerSwarm({ dim: 2, bounds: box, count: 10, lifetime: [1, 1] });
    swarm.ages.fill(0);
    swarm.step(uniform([0, 0]), 0.001, 0.6);
    expect(swarm.respawned).toBe(0);
    swarm.step(uniform([0, 0]), 0.001, 0.6);
    expect(swarm.respawned).toBe(10);
    expect(Array.from(swarm.ages)).toEqual(Array(10).fill(0));
  });

  it('follows a jet field: a lone 2D spin turns tracers counter-clockwise', () => {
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
    const swarm = new TracerSwarm({ dim: 2, bounds: box, count: 1, lifetime: [100, 100] });
    swarm.positions.set([0.5, 0]);
    swarm.ages[0] = 0;
    swarm.step(field, 0.01);
    expect(swarm.positions[1]).toBeGreaterThan(0);
  });

  it('is deterministic for a seed', () => {
    const a = new TracerSwarm({ dim: 2, bounds: box, count: 5, seed: 9 });
    const b = new TracerSwarm({ dim: 2, bounds: box, count: 5, seed: 9 });
    expect(Array.from(a.positions)).toEqual(Array.from(b.positions));
    expect(seededRandom(1)()).not.toBe(seededRandom(2)());
  });

  it('refuses bad options and steps with a message naming the value', () => {
    expect(
      () => new TracerSwarm({ dim: 2, bounds: { min: [0, 0], max: [0, 1] }, count: 1 }),
    ).toThrow(/bounds must be 2D with min < max/);
    expect(() => new TracerSwarm({ dim: 2, bounds: box, count: -1 })).toThrow(
      /count must be an integer >= 0, got -1/,
    );
    expect(() => new TracerSwarm({ dim: 2, bounds: box, count: 1, lifetime: [0, 1] })).toThrow(
      /lifetime/,
    );
    const swarm = new TracerSwarm({ dim: 2, bounds: box, count: 1 });
    expect(() => swarm.step(uniform([0, 0, 0]), 0.1)).toThrow(/field.dim must be 2, got 3/);
    expect(() => swarm.step(rotation, Number.NaN)).toThrow(/dt must be a finite number/);
  });
});
