import { describe, expect, it } from 'vitest';
import type { Element, Particle } from '../../src/model/document';
import { discreteFrames, generatorFrames, type V3 } from '../../src/view/frames';

const circle = (k: number): V3[] =>
  Array.from({ length: k }, (_, i) => [
    Math.cos((2 * Math.PI * i) / k),
    Math.sin((2 * Math.PI * i) / k),
    0,
  ]);
const dot = (a: V3, b: V3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

describe('discreteFrames', () => {
  it('gives orthonormal frames; on a circle the Frenet normal points to the centre', () => {
    const frames = discreteFrames(circle(16), 'frenet', true);
    for (const f of frames) {
      for (const [a, b] of [
        [f.t, f.n],
        [f.t, f.b],
        [f.n, f.b],
      ])
        expect(Math.abs(dot(a, b))).toBeLessThan(1e-12);
      for (const v of [f.t, f.n, f.b]) expect(Math.abs(dot(v, v) - 1)).toBeLessThan(1e-12);
      expect(dot(f.n, f.origin)).toBeLessThan(-0.99); // -origin is the direction to the centre
      expect(Math.abs(f.b[2])).toBeCloseTo(1, 12);
    }
  });

  it('Bishop frames do not twist along a straight run, and follow the tangent', () => {
    const line: V3[] = [
      [0, 0, 0],
      [1, 0, 0],
      [2, 0, 0],
      [3, 0, 0],
    ];
    const frames = discreteFrames(line, 'bishop');
    for (const f of frames) {
      expect(f.t).toEqual([1, 0, 0]);
      expect(f.n).toEqual(frames[0].n);
    }
    expect(() => discreteFrames([[0, 0, 0]], 'frenet')).toThrow(/at least 2/);
  });
});

describe('generatorFrames', () => {
  const at = (position: number[], element: string, sigma = 0.5): Particle =>
    ({ position, sigma, order: 0, momentum: [1, 0, 0], element }) as Particle;
  const ring = circle(8).map((p) => at(p, 'ring'));
  const elements = [
    { id: 'ring', type: 'circle' },
    { id: 'path', type: 'curve', closed: false, frame: 'bishop' },
    { id: 'dots', type: 'grid' },
  ] as unknown as Element[];

  it('frames the particles of curves, circles and helices, axes 0.6 sigma long', () => {
    const path = [at([0, 0, 0], 'path', 1), at([1, 0, 0], 'path', 1), at([2, 0, 0], 'path', 1)];
    const grid = [at([0, 1, 0], 'dots'), at([1, 1, 0], 'dots')];
    const { frames, lengths } = generatorFrames(elements, [...ring, ...path, ...grid]);
    expect(frames).toHaveLength(8 + 3);
    expect(lengths).toEqual([...Array(8).fill(0.3), 0.6, 0.6, 0.6]);
    // a circle is closed: its first frame's tangent runs along the circle, not to its neighbour
    expect(Math.abs(dot(frames[0].t, [0, 1, 0]))).toBeCloseTo(1, 12);
    expect(frames[8].t).toEqual([1, 0, 0]);
  });

  it('gives an element with fewer than two generated particles no frames', () => {
    expect(generatorFrames(elements, [at([0, 0, 0], 'path')]).frames).toEqual([]);
  });
});
