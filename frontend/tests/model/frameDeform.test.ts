import { describe, expect, it } from 'vitest';
import { type DensityGrid, cellSize, centroidOf, massOf } from '../../src/model/densityGrid';
import { deformDensity } from '../../src/model/frameDeform';
import { JetField } from '../../src/model/jetField';
import type { VelocityField } from '../../src/model/tracers';
import { VelocityGrid } from '../../src/model/velocityGrid';

/** A Gaussian blob of density (peak 1) on an n-per-axis grid over `box`. */
function blob(
  box: { min: number[]; max: number[] },
  n: number,
  centre: number[],
  radius: number,
): DensityGrid {
  const dim = box.min.length as 2 | 3;
  const shape: [number, number, number] = [n, n, dim === 3 ? n : 1];
  const grid = { dim, shape, min: box.min, max: box.max, data: new Float32Array(0) };
  const h = cellSize(grid);
  const data = new Float32Array(shape[0] * shape[1] * shape[2]);
  let c = 0;
  for (let k = 0; k < shape[2]; k++) {
    for (let j = 0; j < shape[1]; j++) {
      for (let i = 0; i < shape[0]; i++, c++) {
        const p = [i, j, k].slice(0, dim).map((q, a) => box.min[a] + (q + 0.5) * h[a]);
        const r2 = p.reduce((s, x, a) => s + (x - centre[a]) ** 2, 0);
        data[c] = Math.exp(-r2 / (2 * radius * radius));
      }
    }
  }
  return { ...grid, data };
}

const BOX2 = { min: [-2, -2], max: [2, 2] };

/** One 0-jet with a huge sigma: u = p to many digits over the box (issue 22's test field). */
const nearUniform = (p: number[]) =>
  new JetField([{ position: p.map(() => 0), sigma: 1e4, momentum: p }], {
    dim: p.length as 2 | 3,
    a: 1,
  });

/** A rigid rotation at rate omega (a formula: the input of the deform, not under test). */
const rotation = (omega: number): VelocityField => ({
  dim: 2,
  velocityAt(x, out) {
    out[0] = -omega * x[1];
    out[1] = omega * x[0];
    return out;
  },
});

describe('deformDensity', () => {
  it('a near-uniform field moves a blob by u T (centroid within a tenth of a cell)', () => {
    const grid = blob(BOX2, 128, [-0.6, 0.3], 0.2);
    const u = [0.5, -0.2];
    const velocity = VelocityGrid.sample(nearUniform(u), BOX2, 33);
    const T = 1.5;
    const result = deformDensity(grid, velocity, T);
    const [cx, cy] = centroidOf(grid, result.density)!;
    const h = cellSize(grid)[0];
    expect(Math.abs(cx - (-0.6 + u[0] * T))).toBeLessThan(0.1 * h);
    expect(Math.abs(cy - (0.3 + u[1] * T))).toBeLessThan(0.1 * h);
    expect(result.maxDisplacement).toBeCloseTo(Math.hypot(u[0], u[1]) * T, 3);
    // away from the edges the shift keeps the mass up to float32 sums
    expect(Math.abs(result.massChange)).toBeLessThan(1e-3);
  });

  it('zero T is the identity, bit for bit, with no displacement', () => {
    const grid = blob(BOX2, 64, [0.2, 0.1], 0.3);
    const velocity = VelocityGrid.sample(rotation(2), BOX2, 33);
    const result = deformDensity(grid, velocity, 0);
    expect(result.density).toEqual(grid.data);
    expect(result.density).not.toBe(grid.data);
    expect(result.maxDisplacement).toBe(0);
    expect(result.massChange).toBe(0);
  });

  it('a rotation turns the blob by omega T; mass within 2 % (bilinear reads)', () => {
    const grid = blob(BOX2, 128, [1, 0], 0.15);
    const omega = Math.PI / 2;
    const velocity = VelocityGrid.sample(rotation(omega), BOX2, 65);
    const result = deformDensity(grid, velocity, 1);
    const [cx, cy] = centroidOf(grid, result.density)!;
    expect(Math.abs(Math.atan2(cy, cx) - omega)).toBeLessThan(0.02);
    expect(Math.abs(Math.hypot(cx, cy) - 1)).toBeLessThan(0.02);
    expect(Math.abs(result.massChange)).toBeLessThan(0.02);
    expect(result.massBefore).toBeCloseTo(massOf(grid), 9);
  });

  it('a spin 1-jet keeps the mass within 2 %; a coarse lattice draws nearly the same', () => {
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
    const grid = blob(BOX2, 96, [0.5, 0], 0.2);
    const velocity = VelocityGrid.sample(field, BOX2, 65);
    // its rotation rate is about 5 at r = 0.5: T = 0.2 turns the blob by about a radian
    const full = deformDensity(grid, velocity, 0.2);
    const coarse = deformDensity(grid, velocity, 0.2, { stride: 2 });
    expect(full.maxDisplacement).toBeGreaterThan(0.1);
    expect(Math.abs(full.massChange)).toBeLessThan(0.02);
    expect(coarse.traced).toBeLessThan(full.traced / 3.5);
    let worst = 0;
    let l1 = 0;
    let sum = 0;
    for (let c = 0; c < full.density.length; c++) {
      const diff = Math.abs(full.density[c] - coarse.density[c]);
      worst = Math.max(worst, diff);
      l1 += diff;
      sum += full.density[c];
    }
    expect(worst).toBeLessThan(0.1); // of a peak of 1
    expect(l1 / sum).toBeLessThan(0.03);
  });

  it('3D: a near-uniform field moves a blob by u T', () => {
    const box = { min: [-1, -1, -1], max: [1, 1, 1] };
    const grid = blob(box, 32, [-0.3, 0, 0.2], 0.15);
    const u = [0.2, 0.1, -0.15];
    const velocity = VelocityGrid.sample(nearUniform(u), box, 9);
    const T = 2;
    const result = deformDensity(grid, velocity, T, { stride: 2 });
    const centre = centroidOf(grid, result.density)!;
    const h = cellSize(grid)[0];
    [-0.3, 0, 0.2].forEach((c, a) =>
      expect(Math.abs(centre[a] - (c + u[a] * T))).toBeLessThan(h / 4),
    );
    expect(Math.abs(result.massChange)).toBeLessThan(1e-3);
  });

  it('refuses a field of another dimension, a bad T and a bad stride', () => {
    const grid = blob(BOX2, 8, [0, 0], 0.5);
    const box3 = { min: [-1, -1, -1], max: [1, 1, 1] };
    const three = VelocityGrid.sample(nearUniform([1, 0, 0]), box3, 3);
    expect(() => deformDensity(grid, three, 1)).toThrow(/3D but the frame is 2D/);
    const two = VelocityGrid.sample(rotation(1), BOX2, 3);
    expect(() => deformDensity(grid, two, Number.NaN)).toThrow(/time/);
    expect(() => deformDensity(grid, two, 1, { stride: 0 })).toThrow(/stride/);
  });
});
