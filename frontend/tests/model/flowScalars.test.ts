import { describe, expect, it } from 'vitest';
import {
  coloringsFor,
  kthSmallest,
  lineScalars,
  ScalarProbe,
  scalarInfo,
  scalarRange,
  unitOf,
} from '../../src/model/flowScalars';
import { JetField } from '../../src/model/jetField';

const spin = new JetField(
  [{ position: [0, 0], sigma: 0.5, momentum: [0.2, 0], mu: [[0, -0.2], [0.2, 0]] }],
  { dim: 2, a: 1 },
);

describe('flow scalars', () => {
  it('offers z components and |omega| only in 3D; 2D vorticity is signed', () => {
    expect(coloringsFor(2)).toEqual(['speed', 'vorticity', 'velocity x', 'velocity y']);
    expect(coloringsFor(3)).toContain('vorticity z');
    expect(scalarInfo('vorticity', 2)).toMatchObject({ signed: true, label: 'vorticity ω' });
    expect(scalarInfo('vorticity', 3)).toMatchObject({ signed: false, label: 'vorticity |ω|' });
    expect(scalarInfo('speed', 3).gradient).toBe(false);
  });

  it('evaluates speed, components and vorticity at a point', () => {
    const point = [0.3, 0.1];
    const { velocity, gradient } = spin.sample(point);
    expect(new ScalarProbe(spin, 'speed').at(point)).toBeCloseTo(Math.hypot(...velocity), 12);
    expect(new ScalarProbe(spin, 'velocity y').at(point)).toBeCloseTo(velocity[1], 12);
    const omega = gradient[2] - gradient[1];
    expect(new ScalarProbe(spin, 'vorticity').at(point)).toBeCloseTo(omega, 12);
    expect(new ScalarProbe(spin, 'divergence').at(point)).toBeCloseTo(0, 12);
  });

  it('interpolates between evaluated vertices, close to evaluating every vertex', () => {
    // vertices sigma / 16 apart, evaluated every sigma / 8
    const points = Array.from({ length: 41 }, (_, k) => [-0.6 + k * 0.03, 0.1 + 0.01 * k]);
    const lines = [{ points }, { points: points.slice(0, 3) }];
    const probe = new ScalarProbe(spin, 'vorticity');
    const every = lineScalars(probe, lines, 1);
    const sparse = lineScalars(probe, lines, 2);
    expect(every.length).toBe(44);
    let worst = 0;
    for (let k = 0; k < every.length; k++) worst = Math.max(worst, Math.abs(every[k] - sparse[k]));
    const top = Math.max(...Array.from(every, Math.abs));
    expect(worst).toBeLessThan(0.05 * top);
    // evaluated vertices are exact: the first and the last of each line
    expect(sparse[0]).toBe(every[0]);
    expect(sparse[40]).toBe(every[40]);
    expect(sparse[43]).toBe(every[43]);
  });

  it('maps values onto a ramp: symmetric ranges for signed scalars, clamped beyond', () => {
    const values = new Float32Array([-3, 1, 2, -0.5]);
    expect(scalarRange(values, 4, true)).toEqual([-3, 3]);
    expect(scalarRange(values, 4, false)).toEqual([0, 3]);
    expect(unitOf(0, [-3, 3])).toBe(0.5);
    expect(unitOf(-3, [-3, 3])).toBe(0);
    expect(unitOf(1.5, [-3, 3])).toBe(0.75);
    expect(unitOf(9, [-3, 3])).toBe(1);
    expect(unitOf(1, [0, 0])).toBe(0);
    expect(unitOf(1, [-0, 0])).toBe(0);
  });

  it('a quantile range leaves out a few peaks', () => {
    const values = new Float32Array(100).fill(1);
    values[7] = 50;
    expect(scalarRange(values, 100, false, 0.98)).toEqual([0, 1]);
    expect(scalarRange(values, 100, false)).toEqual([0, 50]);
  });

  it('selects the k-th smallest as a sort does, with ties, runs and NaN-free noise', () => {
    let seed = 7;
    const random = () => {
      seed = (seed * 16807) % 2147483647;
      return seed / 2147483647;
    };
    const sets = [
      Float32Array.from({ length: 1001 }, random),
      Float32Array.from({ length: 500 }, (_, i) => Math.floor(i / 100)), // long runs of ties
      new Float32Array(64).fill(3),
      Float32Array.from({ length: 300 }, (_, i) => 300 - i), // descending
      new Float32Array([5]),
    ];
    for (const set of sets) {
      const sorted = Float32Array.from(set).sort();
      for (const k of [0, 1, set.length >> 1, Math.floor(0.99 * (set.length - 1)), set.length - 1])
        if (k < set.length) expect(kthSmallest(Float32Array.from(set), k)).toBe(sorted[k]);
    }
    expect(() => kthSmallest(new Float32Array(3), 3)).toThrow(/k must be in \[0, 3\)/);
  });
});
