import { describe, expect, it } from 'vitest';
import { type FieldParticle, JetField } from '../../src/model/jetField';
import { type MovingState, ScatterMotion, scatterRates } from '../../src/model/scatterMotion';

const SCENERY = { dim: 2 as const, a: 1 };
const SIGMA = 0.6;

/** H = 1/2 sum (p . u(q) + mu : grad u(q)) over every particle, by the browser's field. */
function energy(all: readonly FieldParticle[]): number {
  const field = new JetField(all, { dim: 2, a: 1, tol: 0 });
  let h = 0;
  for (const particle of all) {
    const { velocity, gradient } = field.sample(particle.position);
    h += particle.momentum!.reduce((s, p, i) => s + p * velocity[i], 0);
    if (particle.mu) h += particle.mu.flat().reduce((s, m, j) => s + m * gradient[j], 0);
  }
  return h / 2;
}

const moving: MovingState[] = [
  { position: [0, 0], momentum: [1, 0.2] },
  { position: [0.5, 0.3], momentum: [0.4, -0.6] },
  { position: [-0.2, 0.6], momentum: [-0.3, 0.5] },
];
/** A still 1-jet and a 0-jet of the same sigma around them. */
const others: FieldParticle[] = [
  { position: [0.9, -0.4], momentum: [0, 1], mu: [[0.1, -0.3], [0.2, -0.1]], sigma: SIGMA },
  { position: [-0.8, -0.2], momentum: [0.5, 0.5], sigma: SIGMA },
];
const withSigma = (states: readonly MovingState[]) =>
  states.map((s) => ({ ...s, sigma: SIGMA }));

describe('scatterRates', () => {
  it('q\' = u(q) and p\' = -dH/dq by central differences of H (one shared sigma)', () => {
    const rates = scatterRates(moving, others, SIGMA, SCENERY);
    const field = new JetField([...others, ...withSigma(moving)], { dim: 2, a: 1 });
    const h = 1e-5;
    moving.forEach((m, c) => {
      expect(rates[c].position).toEqual(Array.from(field.velocityAt(m.position)));
      for (let k = 0; k < 2; k++) {
        const move = (s: MovingState, delta: number) => ({
          ...s,
          position: s.position.map((x, i) => (i === k ? x + delta : x)),
        });
        const shifted = (delta: number) =>
          withSigma(moving.map((s, j) => (j === c ? move(s, delta) : s)));
        const [up, down] = [shifted(h), shifted(-h)];
        const dH = (energy([...others, ...up]) - energy([...others, ...down])) / (2 * h);
        expect(rates[c].momentum[k]).toBeCloseTo(-dH, 6);
      }
    });
  });
});

describe('ScatterMotion', () => {
  it('conserves the energy and the total momentum of free particles, and they interact', () => {
    const motion = new ScatterMotion(moving, SIGMA, SCENERY, [], 1 / 200);
    const h0 = energy(withSigma(moving));
    const total = (s: readonly MovingState[]) =>
      [0, 1].map((i) => s.reduce((sum, m) => sum + m.momentum[i], 0));
    motion.advanceTo(0.5, () => []);
    const after = motion.states;
    expect(motion.time).toBe(0.5);
    expect(Math.abs(energy(withSigma(after)) / h0 - 1)).toBeLessThan(1e-7);
    total(after).forEach((p, i) => expect(p).toBeCloseTo(total(moving)[i], 10));
    // the pair forces change every momentum
    after.forEach((m, j) =>
      expect(Math.hypot(m.momentum[0] - moving[j].momentum[0],
        m.momentum[1] - moving[j].momentum[1])).toBeGreaterThan(1e-3));  // prettier-ignore
  });

  it('a lone particle drifts at its own momentum and refuses a bad sigma', () => {
    const motion = new ScatterMotion([{ position: [0, 0], momentum: [2, -1] }], SIGMA, SCENERY);
    motion.advanceTo(0.25, () => []);
    expect(motion.states[0].position[0]).toBeCloseTo(0.5, 12);
    expect(motion.states[0].position[1]).toBeCloseTo(-0.25, 12);
    expect(() => new ScatterMotion([], 0, SCENERY)).toThrow('sigma');
  });
});

describe('ScatterMotion among held particles', () => {
  it('moves the same whether the still ones are held or given as driven', () => {
    const held = new ScatterMotion(moving, SIGMA, SCENERY, others);
    const driven = new ScatterMotion(moving, SIGMA, SCENERY);
    held.advanceTo(0.2, () => []);
    driven.advanceTo(0.2, () => others);
    held.states.forEach((s, j) =>
      s.position.forEach((x, i) => expect(x).toBeCloseTo(driven.states[j].position[i], 8)));
  });
});
