import { describe, expect, it } from 'vitest';
import { JetField } from '../../src/model/jetField';
import { SmokeGrid } from '../../src/model/smoke';
import type { VelocityField } from '../../src/model/tracers';

/** A velocity given by a formula (the input of the advection, not the thing under test). */
const flow = (u: (x: number, y: number) => [number, number]): VelocityField => ({
  dim: 2,
  velocityAt(x, out) {
    const [a, b] = u(x[0], x[1]);
    out[0] = a;
    out[1] = b;
    return out;
  },
});

const BOX = { min: [-1, -1], max: [1, 1] };

function run(grid: SmokeGrid, steps: number, dt: number): void {
  for (let k = 0; k < steps; k++) grid.step(dt);
}

describe('SmokeGrid', () => {
  it('lays square cells over the box, the longer side at the resolution', () => {
    const grid = new SmokeGrid({ bounds: { min: [-3, -2], max: [3, 2] }, resolution: 120 });
    expect([grid.nx, grid.ny]).toEqual([120, 80]);
    expect(grid.hx).toBeCloseTo(grid.hy, 12);
    expect(grid.density.length).toBe(120 * 80);
  });

  it('a puff adds its mass, centred where it was placed', () => {
    const grid = new SmokeGrid({ bounds: BOX, resolution: 128 });
    grid.addPuff({ position: [0.3, -0.2], radius: 0.08, amount: 2 });
    expect(grid.total).toBeCloseTo(2, 5);
    const [cx, cy] = grid.centroid()!;
    expect(Math.abs(cx - 0.3)).toBeLessThan(grid.hx / 2);
    expect(Math.abs(cy + 0.2)).toBeLessThan(grid.hy / 2);
  });

  it('a uniform velocity moves the blob by u t (centroid within a cell), mass exactly kept', () => {
    const grid = new SmokeGrid({ bounds: BOX, resolution: 128 });
    const u: [number, number] = [0.6, -0.25];
    grid.sampleVelocity(flow(() => u));
    grid.addPuff({ position: [-0.4, 0.3], radius: 0.1, amount: 1 });
    const dt = 1 / 60;
    run(grid, 60, dt);
    const t = 60 * dt;
    expect(grid.time).toBeCloseTo(t, 12);
    const [cx, cy] = grid.centroid()!;
    expect(Math.abs(cx - (-0.4 + u[0] * t))).toBeLessThan(grid.hx);
    expect(Math.abs(cy - (0.3 + u[1] * t))).toBeLessThan(grid.hy);
    // away from the edges every cell hands on all it has (float32 sums: 1e-4)
    expect(grid.total).toBeCloseTo(1, 4);
  });

  it('a rotation turns the blob by the angle; mass within 3 % over a quarter turn', () => {
    const grid = new SmokeGrid({ bounds: BOX, resolution: 128 });
    const omega = Math.PI / 2; // a quarter turn per unit time
    grid.sampleVelocity(flow((x, y) => [-omega * y, omega * x]));
    grid.addPuff({ position: [0.5, 0], radius: 0.08, amount: 1 });
    run(grid, 60, 1 / 60);
    const [cx, cy] = grid.centroid()!;
    const angle = Math.atan2(cy, cx);
    expect(Math.abs(angle - omega)).toBeLessThan(grid.hx / 0.5); // a cell at radius 0.5
    expect(Math.abs(Math.hypot(cx, cy) - 0.5)).toBeLessThan(grid.hx);
    expect(Math.abs(grid.total - 1)).toBeLessThan(0.03);
  });

  it('smoke carried out of the box is gone; clean air flows in', () => {
    const grid = new SmokeGrid({ bounds: BOX, resolution: 64 });
    grid.sampleVelocity(flow(() => [1, 0]));
    grid.addPuff({ position: [0.8, 0], radius: 0.05, amount: 1 });
    run(grid, 30, 1 / 30);
    expect(grid.total).toBeLessThan(1e-6);
  });

  it('reset clears the density and the clock, keeps the emitter', () => {
    const grid = new SmokeGrid({ bounds: BOX, resolution: 64 });
    grid.addPuff({ position: [0, 0], radius: 0.1, amount: 1 });
    grid.setEmitter({ position: [0, 0], radius: 0.1, amount: 1 });
    run(grid, 3, 0.1);
    grid.reset();
    expect(grid.total).toBe(0);
    expect(grid.centroid()).toBeNull();
    expect(grid.steps).toBe(0);
    expect(grid.time).toBe(0);
    expect(grid.emitting).not.toBeNull();
  });

  it('an emitter adds rate * dt of mass per step', () => {
    const grid = new SmokeGrid({ bounds: BOX, resolution: 64 });
    grid.setEmitter({ position: [0.2, 0.1], radius: 0.1, amount: 3 });
    grid.step(0.05);
    expect(grid.total).toBeCloseTo(0.15, 5);
    run(grid, 9, 0.05);
    expect(grid.total).toBeCloseTo(1.5, 5);
    grid.setEmitter(null);
    grid.step(0.05);
    expect(grid.total).toBeCloseTo(1.5, 5);
  });

  it('dissipation takes exp(-k dt) per step; 0 keeps everything', () => {
    const grid = new SmokeGrid({ bounds: BOX, resolution: 64, dissipation: 0.5 });
    grid.addPuff({ position: [0, 0], radius: 0.1, amount: 1 });
    run(grid, 10, 0.1);
    expect(grid.total).toBeCloseTo(Math.exp(-0.5), 5);
  });

  it('samples the solved field of one particle: the smoke moves with its momentum', () => {
    const field = new JetField([{ position: [0, 0], sigma: 0.5, momentum: [1, 0] }], {
      dim: 2,
      a: 1,
    });
    const grid = new SmokeGrid({ bounds: BOX, resolution: 96, velocityNodes: 33 });
    grid.sampleVelocity(field);
    expect(grid.maxSpeed).toBeCloseTo(1, 2);
    grid.addPuff({ position: [-0.2, 0], radius: 0.05, amount: 1 });
    run(grid, 20, 1 / 60);
    const [cx, cy] = grid.centroid()!;
    expect(cx).toBeGreaterThan(-0.2 + 0.5 * (20 / 60));
    expect(Math.abs(cy)).toBeLessThan(grid.hy);
    grid.clearVelocity();
    const before = grid.centroid()!;
    run(grid, 5, 1 / 60);
    expect(grid.centroid()![0]).toBeCloseTo(before[0], 5);
  });

  it('refuses a 3D field, bad sources and a bad dt', () => {
    const grid = new SmokeGrid({ bounds: BOX, resolution: 16 });
    const threeD: VelocityField = { dim: 3, velocityAt: (_x, out) => out };
    expect(() => grid.sampleVelocity(threeD)).toThrow(/2D/);
    expect(() => grid.addPuff({ position: [0, 0], radius: 0, amount: 1 })).toThrow(/radius/);
    expect(() => grid.addPuff({ position: [NaN, 0], radius: 1, amount: 1 })).toThrow(/position/);
    expect(() => grid.setEmitter({ position: [0, 0], radius: 1, amount: -1 })).toThrow(/amount/);
    expect(() => grid.step(-1)).toThrow(/dt/);
  });
});
