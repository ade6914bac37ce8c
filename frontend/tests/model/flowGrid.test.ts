import { describe, expect, it } from 'vitest';
import { FlowGrid, type VelocityField, advect } from '../../src/model/flowGrid';
import { JetField } from '../../src/model/jetField';

/** A field given by a formula at each point. */
const fieldOf = (dim: 2 | 3, u: (x: number[]) => number[]): VelocityField => ({
  dim,
  velocities(points) {
    const out = new Float64Array(points.length);
    for (let i = 0; i < points.length; i += dim)
      out.set(u(Array.from({ length: dim }, (_, c) => points[i + c])), i);
    return out;
  },
});

/** Shoelace area of the lattice's outer boundary (2D: first/last rows and columns). */
function boundaryArea(grid: FlowGrid): number {
  const { points, lines, samples, dim } = grid;
  const vertex = (line: number, k: number) => [
    points[(line * samples + k) * dim],
    points[(line * samples + k) * dim + 1],
  ];
  const loop: number[][] = [];
  for (let k = 0; k < samples; k++) loop.push(vertex(0, k)); // bottom, left to right
  for (let k = 1; k < samples; k++) loop.push(vertex(2 * lines - 1, k)); // right, upward
  for (let k = samples - 2; k >= 0; k--) loop.push(vertex(lines - 1, k)); // top, leftward
  for (let k = samples - 2; k > 0; k--) loop.push(vertex(lines, k)); // left, downward
  let twice = 0;
  loop.forEach(([x, y], i) => {
    const [x2, y2] = loop[(i + 1) % loop.length];
    twice += x * y2 - x2 * y;
  });
  return twice / 2;
}

describe('FlowGrid', () => {
  it('lays 24 lines each way over the box, each sampled finer than the lattice', () => {
    const grid = new FlowGrid({ min: [-3, -2], max: [3, 2] }, 2);
    expect(grid.lines).toBe(24);
    expect(grid.points.length).toBe(2 * 24 * grid.samples * 2);
    expect(boundaryArea(grid)).toBeCloseTo(24, 12);
    expect(Array.from(grid.points.slice(0, 2))).toEqual([-3, -2]);
    const grid3 = new FlowGrid({ min: [0, 0, -1], max: [1, 1, 1] }, 3, {
      lines: 3,
      z: 0.25,
    });
    for (let i = 2; i < grid3.points.length; i += 3) expect(grid3.points[i]).toBe(0.25);
  });

  it('a uniform field translates every vertex by u dt steps', () => {
    const u = [0.7, -0.3, 0.2];
    const grid = new FlowGrid({ min: [-1, -1, -1], max: [1, 1, 1] }, 3, { lines: 5 });
    grid.advance(fieldOf(3, () => u), 0.01, 50);
    for (let i = 0; i < grid.points.length; i++)
      expect(Math.abs(grid.points[i] - grid.rest[i] - u[i % 3] * 0.01 * 50)).toBeLessThan(1e-9);
    expect(grid.maxDisplacement()).toBeCloseTo(0.5 * Math.hypot(...u), 9);
  });

  it('a pure spin rotates the lattice and keeps its area (within 1e-6 relative)', () => {
    const omega = 2;
    const spin = fieldOf(2, ([x, y]) => [-omega * y, omega * x]);
    const grid = new FlowGrid({ min: [-1, -0.5], max: [1, 0.5] }, 2, {
      lines: 6,
    });
    const area0 = boundaryArea(grid);
    const [dt, steps] = [0.005, 200];
    grid.advance(spin, dt, steps);
    const angle = omega * dt * steps;
    const [c, s] = [Math.cos(angle), Math.sin(angle)];
    for (let i = 0; i < grid.points.length; i += 2) {
      const [x, y] = [grid.rest[i], grid.rest[i + 1]];
      expect(Math.hypot(grid.points[i] - (c * x - s * y), grid.points[i + 1] - (s * x + c * y)))
        .toBeLessThan(1e-4); // prettier-ignore
    }
    expect(Math.abs(boundaryArea(grid) / area0 - 1)).toBeLessThan(1e-6);
  });

  it('zero dt is the identity', () => {
    const grid = new FlowGrid({ min: [0, 0], max: [2, 1] }, 2, { lines: 4 });
    const field = new JetField([{ position: [1, 0.5], momentum: [1, 0], sigma: 0.5 }], {
      dim: 2,
      a: 1,
    });
    advect(grid.points, field, 0);
    expect(Array.from(grid.points)).toEqual(Array.from(grid.rest));
    grid.advance(field, 0, 10);
    expect(grid.maxDisplacement()).toBe(0);
  });

  it("a jet particle's divergence-free flow moves the lattice and keeps its area", () => {
    const grid = new FlowGrid({ min: [-2, -2], max: [2, 2] }, 2, {
      lines: 8,
      samples: 57,
    });
    const field = new JetField([{ position: [0, 0], momentum: [1, 0], sigma: 0.6 }], {
      dim: 2,
      a: 1,
    });
    const area0 = boundaryArea(grid);
    grid.advance(field, 0.01, 20);
    expect(grid.maxDisplacement()).toBeGreaterThan(0.01);
    expect(Math.abs(boundaryArea(grid) / area0 - 1)).toBeLessThan(1e-3);
    grid.reset();
    expect(grid.maxDisplacement()).toBe(0);
  });

  it('refuses a field of the other dimension and a lattice of fewer than two lines', () => {
    const grid = new FlowGrid({ min: [0, 0], max: [1, 1] }, 2);
    expect(() =>
      grid.advance(
        fieldOf(3, () => [0, 0, 0]),
        0.1,
      ),
    ).toThrow(/3D.*2D/);
    expect(() => new FlowGrid({ min: [0, 0], max: [1, 1] }, 2, { lines: 1 })).toThrow(/lines/);
  });
});
