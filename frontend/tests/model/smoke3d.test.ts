import { describe, expect, it } from 'vitest';
import { JetField } from '../../src/model/jetField';
import { SmokeGrid3d } from '../../src/model/smoke3d';
import type { VelocityField } from '../../src/model/tracers';

/** A velocity given by a formula (the input of the advection, not the thing under test). */
const flow = (u: (x: number, y: number, z: number) => [number, number, number]): VelocityField => ({
  dim: 3,
  velocityAt(x, out) {
    out.set(u(x[0], x[1], x[2]));
    return out;
  },
});

const BOX = { min: [-1, -1, -1], max: [1, 1, 1] };

function run(grid: SmokeGrid3d, steps: number, dt: number): void {
  for (let k = 0; k < steps; k++) grid.step(dt);
}

describe('SmokeGrid3d', () => {
  it('lays cubic cells over the box, the longer side at the resolution', () => {
    const grid = new SmokeGrid3d({ bounds: { min: [-3, -1, -3], max: [3, 5, 3] }, resolution: 24 });
    expect([grid.nx, grid.ny, grid.nz]).toEqual([24, 24, 24]);
    const flat = new SmokeGrid3d({ bounds: { min: [0, 0, 0], max: [4, 2, 1] }, resolution: 32 });
    expect([flat.nx, flat.ny, flat.nz]).toEqual([32, 16, 8]);
  });

  it('a puff adds its mass, centred where it was placed', () => {
    const grid = new SmokeGrid3d({ bounds: BOX, resolution: 32 });
    grid.addPuff({ position: [0.3, -0.2, 0.1], radius: 0.12, amount: 2 });
    expect(grid.total).toBeCloseTo(2, 4);
    const c = grid.centroid()!;
    [0.3, -0.2, 0.1].forEach((x, a) => expect(Math.abs(c[a] - x)).toBeLessThan(grid.h[a] / 2));
  });

  it('a uniform velocity moves the blob by u t (within a cell), mass kept', () => {
    const grid = new SmokeGrid3d({ bounds: BOX, resolution: 32, velocityNodes: 5 });
    const u: [number, number, number] = [0.4, -0.2, 0.3];
    grid.sampleVelocity(flow(() => u));
    grid.addPuff({ position: [-0.3, 0.2, -0.3], radius: 0.15, amount: 1 });
    run(grid, 30, 1 / 30);
    const c = grid.centroid()!;
    [-0.3, 0.2, -0.3].forEach((x, a) =>
      expect(Math.abs(c[a] - (x + u[a] * grid.time))).toBeLessThan(grid.h[a]),
    );
    expect(grid.total).toBeCloseTo(1, 3);
  });

  it('a rotation about y turns the blob by the angle; mass within 3 %; y stays', () => {
    const grid = new SmokeGrid3d({ bounds: BOX, resolution: 40 });
    const omega = Math.PI / 2;
    // about +y: (x, z) turns from z towards x
    grid.sampleVelocity(flow((x, _y, z) => [omega * z, 0, -omega * x]));
    grid.addPuff({ position: [0.5, 0, 0], radius: 0.1, amount: 1 });
    run(grid, 30, 1 / 30);
    const [cx, cy, cz] = grid.centroid()!;
    expect(Math.abs(Math.atan2(-cz, cx) - omega)).toBeLessThan(0.1);
    expect(Math.abs(cy)).toBeLessThan(grid.h[1]);
    expect(Math.abs(grid.total - 1)).toBeLessThan(0.03);
  });

  it("a spinning, rising jet carries a puff up its axis (a tornado's core)", () => {
    const field = new JetField(
      [
        {
          position: [0, 0, 0],
          sigma: 1,
          momentum: [0, 1, 0],
          mu: [
            [0, 0, 1],
            [0, 0, 0],
            [-1, 0, 0],
          ],
        },
      ],
      { dim: 3, a: 1 },
    );
    const grid = new SmokeGrid3d({ bounds: { min: [-2, -2, -2], max: [2, 2, 2] }, resolution: 32 });
    grid.sampleVelocity(field);
    grid.addPuff({ position: [0.3, -0.8, 0], radius: 0.15, amount: 1 });
    const start = grid.centroid()!;
    run(grid, 20, 1 / 30);
    const end = grid.centroid()!;
    expect(end[1]).toBeGreaterThan(start[1] + 0.2);
  });

  it('reset empties; the emitter adds rate * dt; a bad dt or source is refused', () => {
    const grid = new SmokeGrid3d({ bounds: BOX, resolution: 16 });
    grid.setEmitter({ position: [0, 0, 0], radius: 0.2, amount: 3 });
    grid.step(0.1);
    expect(grid.total).toBeCloseTo(0.3, 5);
    grid.reset();
    expect(grid.total).toBe(0);
    expect(grid.centroid()).toBeNull();
    expect(grid.steps).toBe(0);
    expect(() => grid.step(-1)).toThrow(/dt/);
    expect(() => grid.addPuff({ position: [0, 0], radius: 1, amount: 1 })).toThrow(/position/);
    expect(() => grid.sampleVelocity({ dim: 2, velocityAt: (_x, o) => o })).toThrow(/3D/);
  });
});
