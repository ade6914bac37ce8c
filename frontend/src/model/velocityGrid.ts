/**
 * A velocity field sampled once on a lattice of nodes spanning a box (edges included), then read
 * by bilinear (2D) or trilinear (3D) interpolation, clamped to the box: the frame backdrop's
 * deform and the 3D smoke trace many points through one field, and a solve costs one evaluation
 * per node instead of one per traced point and step (plain TypeScript, no DOM).
 */
import type { VelocityField } from './tracers';

export interface Box {
  readonly min: readonly number[];
  readonly max: readonly number[];
}

export class VelocityGrid {
  readonly dim: 2 | 3;
  /** Nodes per axis (1 along z in 2D). */
  readonly nodes: readonly [number, number, number];
  readonly min: readonly [number, number, number];
  /** Node spacing per axis (1 along z in 2D). */
  readonly step: readonly [number, number, number];
  /** Largest speed at the nodes. */
  readonly maxSpeed: number;
  /** (nz, ny, nx, dim): node (a, b, c) at ((c * ny + b) * nx + a) * dim. */
  private readonly values: Float32Array;

  private constructor(
    dim: 2 | 3,
    nodes: [number, number, number],
    min: [number, number, number],
    step: [number, number, number],
    values: Float32Array,
    maxSpeed: number,
  ) {
    this.dim = dim;
    this.nodes = nodes;
    this.min = min;
    this.step = step;
    this.values = values;
    this.maxSpeed = maxSpeed;
  }

  /**
   * Evaluate `field` on nodes over `box`: `longer` nodes along the box's longer side, the other
   * axes in proportion (at least 2 each).
   */
  static sample(field: VelocityField, box: Box, longer: number): VelocityGrid {
    const d = field.dim;
    if (box.min.length !== d || box.max.length !== d || !box.min.every((lo, i) => lo < box.max[i]))
      throw new RangeError(`box must be ${d}D with min < max, got ${JSON.stringify(box)}`);
    if (!(Number.isInteger(longer) && longer >= 2))
      throw new RangeError(`nodes must be an integer >= 2, got ${longer}`);
    const sizes = box.max.map((hi, i) => hi - box.min[i]);
    const extent = Math.max(...sizes);
    const count = (i: number) =>
      i < d ? Math.max(2, Math.round((longer * sizes[i]) / extent)) : 1;
    const nodes: [number, number, number] = [count(0), count(1), count(2)];
    const min: [number, number, number] = [box.min[0], box.min[1], d === 3 ? box.min[2] : 0];
    const step = nodes.map((n, i) => (i < d ? sizes[i] / (n - 1) : 1)) as [
      number,
      number,
      number,
    ];
    const [nx, ny, nz] = nodes;
    const values = new Float32Array(nx * ny * nz * d);
    const point = new Float64Array(d);
    const out = new Float64Array(d);
    let max2 = 0;
    for (let c = 0; c < nz; c++) {
      for (let b = 0; b < ny; b++) {
        for (let a = 0; a < nx; a++) {
          point[0] = min[0] + a * step[0];
          point[1] = min[1] + b * step[1];
          if (d === 3) point[2] = min[2] + c * step[2];
          field.velocityAt(point, out);
          const o = ((c * ny + b) * nx + a) * d;
          let s2 = 0;
          for (let i = 0; i < d; i++) {
            values[o + i] = out[i];
            s2 += out[i] * out[i];
          }
          max2 = Math.max(max2, s2);
        }
      }
    }
    return new VelocityGrid(d, nodes, min, step, values, Math.sqrt(max2));
  }

  /** Still air over `box`. */
  static still(box: Box): VelocityGrid {
    const dim = box.min.length === 3 ? 3 : 2;
    const zero: VelocityField = {
      dim,
      velocityAt: (_x, out) => out.fill(0),
    };
    return VelocityGrid.sample(zero, box, 2);
  }

  /** Smallest node spacing. */
  get spacing(): number {
    return Math.min(...this.step.slice(0, this.dim));
  }

  /** u at world point (x, y, z) (z ignored in 2D) into out[0..dim), clamped to the box. */
  at(x: number, y: number, z: number, out: Float64Array): void {
    const d = this.dim;
    const [nx, ny, nz] = this.nodes;
    const fx = clamp((x - this.min[0]) / this.step[0], nx - 1);
    const fy = clamp((y - this.min[1]) / this.step[1], ny - 1);
    const a0 = Math.min(nx - 2, Math.floor(fx));
    const b0 = Math.min(ny - 2, Math.floor(fy));
    const tx = fx - a0;
    const ty = fy - b0;
    const v = this.values;
    if (d === 2) {
      const k = (b0 * nx + a0) * 2;
      const up = nx * 2;
      for (let i = 0; i < 2; i++) {
        const bottom = (1 - tx) * v[k + i] + tx * v[k + 2 + i];
        const top = (1 - tx) * v[k + up + i] + tx * v[k + up + 2 + i];
        out[i] = (1 - ty) * bottom + ty * top;
      }
      return;
    }
    const fz = clamp((z - this.min[2]) / this.step[2], nz - 1);
    const c0 = Math.min(nz - 2, Math.floor(fz));
    const tz = fz - c0;
    const k = ((c0 * ny + b0) * nx + a0) * 3;
    const sy = nx * 3;
    const sz = nx * ny * 3;
    for (let i = 0; i < 3; i++) {
      const o = k + i;
      const x00 = (1 - tx) * v[o] + tx * v[o + 3];
      const x10 = (1 - tx) * v[o + sy] + tx * v[o + sy + 3];
      const x01 = (1 - tx) * v[o + sz] + tx * v[o + sz + 3];
      const x11 = (1 - tx) * v[o + sz + sy] + tx * v[o + sz + sy + 3];
      out[i] = (1 - tz) * ((1 - ty) * x00 + ty * x10) + tz * ((1 - ty) * x01 + ty * x11);
    }
  }
}

function clamp(f: number, hi: number): number {
  return f < 0 ? 0 : f > hi ? hi : f;
}
