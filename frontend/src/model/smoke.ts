/**
 * A 2D smoke preview (plain TypeScript, no DOM): a density grid over the scene box carried
 * through a velocity field by semi-Lagrangian advection. Each step traces every cell centre
 * back by dt with RK2 (midpoint) on the bilinearly interpolated velocity and takes the bilinear
 * sample of the density there; outside the box the density is zero (clean air flows in, smoke
 * that leaves is gone). Sources: a puff (a Gaussian blob of a given mass added once) and an
 * optional emitter (a Gaussian adding rate * dt of mass every step).
 *
 * Mass is sum(density) * cell area. A uniform flow keeps it exactly away from the box edges; a
 * non-uniform one changes it by the interpolation error (within a few per cent over a turn).
 */
import { centroidOf, type DensityGrid, massOf } from './densityGrid';
import {
  addStamp,
  checkSmokeOptions,
  checkSource,
  peakOf,
  type SmokeSource,
  type Stamp,
} from './smokeSources';
import type { VelocityField } from './tracers';

export interface SmokeBounds {
  readonly min: readonly number[];
  readonly max: readonly number[];
}

export interface SmokeOptions {
  readonly bounds: SmokeBounds;
  /** Cells along the longer side of the box (the other side keeps the cells square). */
  readonly resolution?: number;
  /** Velocity sample nodes along the longer side (the field is evaluated there, once a solve). */
  readonly velocityNodes?: number;
  /** Fraction of the density lost per unit time (0: none). */
  readonly dissipation?: number;
}

export type { SmokeSource } from './smokeSources';

export const DEFAULT_RESOLUTION = 256;
export const DEFAULT_VELOCITY_NODES = 65;

export class SmokeGrid {
  readonly nx: number;
  readonly ny: number;
  /** Cell sizes. */
  readonly hx: number;
  readonly hy: number;
  readonly min: readonly [number, number];
  readonly max: readonly [number, number];
  readonly dissipation: number;
  /** (ny, nx) row-major: density[j * nx + i] at the centre of cell (i, j). */
  density: Float32Array;
  private next: Float32Array;
  /** Velocity at the cell centres (from the node samples). */
  private readonly u: Float32Array;
  private readonly v: Float32Array;
  private readonly nodesX: number;
  private readonly nodesY: number;
  private emitter: { source: SmokeSource; stamp: Stamp } | null = null;
  /** Largest speed at the velocity nodes. */
  maxSpeed = 0;
  steps = 0;
  time = 0;

  constructor(options: SmokeOptions) {
    const { bounds } = options;
    const [x0, y0] = bounds.min;
    const [x1, y1] = bounds.max;
    if (!(x1 > x0 && y1 > y0)) throw new RangeError('bounds must be 2D with min < max');
    const resolution = options.resolution ?? DEFAULT_RESOLUTION;
    const nodes = options.velocityNodes ?? DEFAULT_VELOCITY_NODES;
    const dissipation = options.dissipation ?? 0;
    checkSmokeOptions(resolution, nodes, dissipation);
    const w = x1 - x0;
    const h = y1 - y0;
    const longer = Math.max(w, h);
    this.nx = Math.max(2, Math.round((resolution * w) / longer));
    this.ny = Math.max(2, Math.round((resolution * h) / longer));
    this.hx = w / this.nx;
    this.hy = h / this.ny;
    this.nodesX = Math.max(2, Math.round((nodes * w) / longer));
    this.nodesY = Math.max(2, Math.round((nodes * h) / longer));
    this.min = [x0, y0];
    this.max = [x1, y1];
    this.dissipation = dissipation;
    const cells = this.nx * this.ny;
    this.density = new Float32Array(cells);
    this.next = new Float32Array(cells);
    this.u = new Float32Array(cells);
    this.v = new Float32Array(cells);
  }

  get cellArea(): number {
    return this.hx * this.hy;
  }

  /** World point of the centre of cell (i, j). */
  cellCentre(i: number, j: number): [number, number] {
    return [this.min[0] + (i + 0.5) * this.hx, this.min[1] + (j + 0.5) * this.hy];
  }

  /**
   * Evaluate `field` on a grid of nodes spanning the box (edges included) and interpolate it to
   * the cell centres: a solve costs nodes^2 evaluations, not one per cell.
   */
  sampleVelocity(field: VelocityField): void {
    if (field.dim !== 2) throw new RangeError(`the smoke preview is 2D, got a ${field.dim}D field`);
    const { nodesX: mx, nodesY: my } = this;
    const [x0, y0] = this.min;
    const sx = (this.max[0] - x0) / (mx - 1);
    const sy = (this.max[1] - y0) / (my - 1);
    const nu = new Float64Array(mx * my);
    const nv = new Float64Array(mx * my);
    const point = new Float64Array(2);
    const out = new Float64Array(2);
    let max = 0;
    for (let b = 0; b < my; b++) {
      for (let a = 0; a < mx; a++) {
        point[0] = x0 + a * sx;
        point[1] = y0 + b * sy;
        field.velocityAt(point, out);
        nu[b * mx + a] = out[0];
        nv[b * mx + a] = out[1];
        max = Math.max(max, Math.hypot(out[0], out[1]));
      }
    }
    this.maxSpeed = max;
    for (let j = 0; j < this.ny; j++) {
      const fy = ((j + 0.5) * this.hy) / sy;
      const b0 = Math.min(my - 2, Math.floor(fy));
      const ty = fy - b0;
      for (let i = 0; i < this.nx; i++) {
        const fx = ((i + 0.5) * this.hx) / sx;
        const a0 = Math.min(mx - 2, Math.floor(fx));
        const tx = fx - a0;
        const k = b0 * mx + a0;
        const w00 = (1 - tx) * (1 - ty);
        const w10 = tx * (1 - ty);
        const w01 = (1 - tx) * ty;
        const w11 = tx * ty;
        const c = j * this.nx + i;
        this.u[c] = w00 * nu[k] + w10 * nu[k + 1] + w01 * nu[k + mx] + w11 * nu[k + mx + 1];
        this.v[c] = w00 * nv[k] + w10 * nv[k + 1] + w01 * nv[k + mx] + w11 * nv[k + mx + 1];
      }
    }
  }

  /** Still air: no velocity anywhere (before any solve, or an empty scene). */
  clearVelocity(): void {
    this.u.fill(0);
    this.v.fill(0);
    this.maxSpeed = 0;
  }

  /** Add a Gaussian blob of `amount` mass at `position` (cut at the box edges, all inside). */
  addPuff(puff: SmokeSource): void {
    checkSource('puff', puff, 2);
    addStamp(this.density, this.stamp(puff), puff.amount);
  }

  /** The continuous emitter (amount: mass per unit time), or null for none. */
  setEmitter(emitter: SmokeSource | null): void {
    if (emitter) checkSource('emitter', emitter, 2);
    this.emitter = emitter ? { source: emitter, stamp: this.stamp(emitter) } : null;
  }

  get emitting(): SmokeSource | null {
    return this.emitter?.source ?? null;
  }

  /** Advance by `dt`: advect, dissipate, then the emitter adds rate * dt of mass. */
  step(dt: number): void {
    if (!(dt >= 0 && Number.isFinite(dt)))
      throw new RangeError(`dt must be a finite number >= 0, got ${dt}`);
    const { nx, ny, u, v, density, next } = this;
    // back-traces in cell units: x_cell = (x - min) / h - 0.5
    const ax = dt / this.hx;
    const ay = dt / this.hy;
    const keep = this.dissipation > 0 ? Math.exp(-this.dissipation * dt) : 1;
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        const c = j * nx + i;
        // RK2 midpoint, backwards: x_mid = x - dt/2 u(x), x_back = x - dt u(x_mid)
        const mi = i - 0.5 * ax * u[c];
        const mj = j - 0.5 * ay * v[c];
        const bi = i - ax * this.sampleClamped(u, mi, mj);
        const bj = j - ay * this.sampleClamped(v, mi, mj);
        next[c] = keep * this.sampleZero(density, bi, bj);
      }
    }
    this.density = next;
    this.next = density;
    if (this.emitter) addStamp(this.density, this.emitter.stamp, this.emitter.source.amount * dt);
    this.steps += 1;
    this.time += dt;
  }

  /** Empty the grid (the velocity and the emitter stay). */
  reset(): void {
    this.density.fill(0);
    this.steps = 0;
    this.time = 0;
  }

  /** Total mass: sum of the density times the cell area. */
  get total(): number {
    return massOf(this.asDensityGrid());
  }

  /** Largest density of a cell. */
  get peak(): number {
    return peakOf(this.density);
  }

  /** Mass-weighted mean position, or null when the grid is empty. */
  centroid(): [number, number] | null {
    return centroidOf(this.asDensityGrid()) as [number, number] | null;
  }

  /** The density as a densityGrid.ts grid (the same array, not a copy). */
  private asDensityGrid(): DensityGrid {
    const shape: [number, number, number] = [this.nx, this.ny, 1];
    return { dim: 2, shape, min: this.min, max: this.max, data: this.density };
  }

  /** Bilinear sample at cell coordinates (fi, fj), clamped to the edge cells. */
  private sampleClamped(f: Float32Array, fi: number, fj: number): number {
    const { nx, ny } = this;
    const ci = Math.min(nx - 1, Math.max(0, fi));
    const cj = Math.min(ny - 1, Math.max(0, fj));
    const i0 = Math.min(nx - 2, Math.floor(ci));
    const j0 = Math.min(ny - 2, Math.floor(cj));
    const tx = ci - i0;
    const ty = cj - j0;
    const k = j0 * nx + i0;
    const bottom = (1 - tx) * f[k] + tx * f[k + 1];
    const top = (1 - tx) * f[k + nx] + tx * f[k + nx + 1];
    return (1 - ty) * bottom + ty * top;
  }

  /** Bilinear sample at cell coordinates (fi, fj), zero beyond the grid. */
  private sampleZero(f: Float32Array, fi: number, fj: number): number {
    const { nx, ny } = this;
    const i0 = Math.floor(fi);
    const j0 = Math.floor(fj);
    if (i0 < -1 || j0 < -1 || i0 >= nx || j0 >= ny) return 0;
    const tx = fi - i0;
    const ty = fj - j0;
    const inI0 = i0 >= 0;
    const inI1 = i0 + 1 < nx;
    const inJ0 = j0 >= 0;
    const inJ1 = j0 + 1 < ny;
    const k = j0 * nx + i0;
    const f00 = inI0 && inJ0 ? f[k] : 0;
    const f10 = inI1 && inJ0 ? f[k + 1] : 0;
    const f01 = inI0 && inJ1 ? f[k + nx] : 0;
    const f11 = inI1 && inJ1 ? f[k + nx + 1] : 0;
    return (1 - ty) * ((1 - tx) * f00 + tx * f10) + ty * ((1 - tx) * f01 + tx * f11);
  }

  /** The cells within 3 radii of the source, weighted exp(-r^2 / 2 radius^2), unit mass. */
  private stamp(source: SmokeSource): Stamp {
    const [px, py] = source.position;
    const reach = 3 * source.radius;
    const [x0, y0] = this.min;
    const iLo = Math.max(0, Math.floor((px - reach - x0) / this.hx));
    const iHi = Math.min(this.nx - 1, Math.ceil((px + reach - x0) / this.hx));
    const jLo = Math.max(0, Math.floor((py - reach - y0) / this.hy));
    const jHi = Math.min(this.ny - 1, Math.ceil((py + reach - y0) / this.hy));
    const cells: number[] = [];
    const weights: number[] = [];
    let sum = 0;
    const inv = 1 / (2 * source.radius * source.radius);
    for (let j = jLo; j <= jHi; j++) {
      for (let i = iLo; i <= iHi; i++) {
        const [cx, cy] = this.cellCentre(i, j);
        const r2 = (cx - px) ** 2 + (cy - py) ** 2;
        if (r2 > reach * reach) continue;
        const w = Math.exp(-r2 * inv);
        cells.push(j * this.nx + i);
        weights.push(w);
        sum += w;
      }
    }
    // a blob smaller than a cell still lands in its cell
    if (sum === 0 && px >= x0 && px <= this.max[0] && py >= y0 && py <= this.max[1]) {
      const i = Math.min(this.nx - 1, Math.floor((px - x0) / this.hx));
      const j = Math.min(this.ny - 1, Math.floor((py - y0) / this.hy));
      cells.push(j * this.nx + i);
      weights.push(1);
      sum = 1;
    }
    const scale = sum > 0 ? 1 / (sum * this.cellArea) : 0;
    return { cells: Int32Array.from(cells), weights: Float32Array.from(weights, (w) => w * scale) };
  }

}
