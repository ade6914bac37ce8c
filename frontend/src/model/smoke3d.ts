/**
 * A 3D smoke preview (plain TypeScript, no DOM): model/smoke.ts's semi-Lagrangian advection on a
 * coarse density grid over a 3D box. The field is sampled once a solve on a lattice of nodes
 * (model/velocityGrid.ts) and interpolated to the cell centres; each step traces every cell
 * centre back by dt with RK2 (midpoint) through the trilinear velocity and takes the trilinear
 * density there, zero outside the box. Sources are Gaussian puffs and an optional emitter.
 *
 * Mass is sum(density) * cell volume: kept exactly by a uniform flow away from the box's faces,
 * changed by the interpolation error otherwise (a few per cent over a turn of a vortex).
 */
import type { VelocityField } from './tracers';
import { VelocityGrid } from './velocityGrid';
import { centroidOf, type DensityGrid, massOf } from './densityGrid';
import type { SmokeBounds } from './smoke';
import {
  addStamp,
  checkSmokeOptions,
  checkSource,
  peakOf,
  type SmokeSource,
  type Stamp,
} from './smokeSources';

export interface Smoke3dOptions {
  readonly bounds: SmokeBounds;
  /** Cells along the longer side of the box (the others keep the cells cubic). */
  readonly resolution?: number;
  /** Velocity nodes along the longer side. */
  readonly velocityNodes?: number;
  /** Fraction of the density lost per unit time (0: none). */
  readonly dissipation?: number;
}

export const DEFAULT_RESOLUTION_3D = 48;
export const DEFAULT_VELOCITY_NODES_3D = 25;

export class SmokeGrid3d {
  readonly nx: number;
  readonly ny: number;
  readonly nz: number;
  /** Cell size (the same on every axis, up to rounding of the counts). */
  readonly h: readonly [number, number, number];
  readonly min: readonly [number, number, number];
  readonly max: readonly [number, number, number];
  readonly dissipation: number;
  /** (nz, ny, nx): density[(k * ny + j) * nx + i] at the centre of cell (i, j, k). */
  density: Float32Array;
  private next: Float32Array;
  /** Velocity at the cell centres, in cells per unit time. */
  private readonly u: Float32Array;
  private readonly v: Float32Array;
  private readonly w: Float32Array;
  private readonly nodes: number;
  private emitter: { source: SmokeSource; stamp: Stamp } | null = null;
  maxSpeed = 0;
  steps = 0;
  time = 0;

  constructor(options: Smoke3dOptions) {
    const { bounds } = options;
    if (
      bounds.min.length !== 3 ||
      bounds.max.length !== 3 ||
      !bounds.min.every((lo, i) => lo < bounds.max[i])
    )
      throw new RangeError('bounds must be 3D with min < max');
    const resolution = options.resolution ?? DEFAULT_RESOLUTION_3D;
    const nodes = options.velocityNodes ?? DEFAULT_VELOCITY_NODES_3D;
    const dissipation = options.dissipation ?? 0;
    checkSmokeOptions(resolution, nodes, dissipation);
    const size = [0, 1, 2].map((a) => bounds.max[a] - bounds.min[a]);
    const longer = Math.max(...size);
    const [nx, ny, nz] = size.map((s) => Math.max(2, Math.round((resolution * s) / longer)));
    this.nx = nx;
    this.ny = ny;
    this.nz = nz;
    this.h = [size[0] / nx, size[1] / ny, size[2] / nz];
    this.min = [bounds.min[0], bounds.min[1], bounds.min[2]];
    this.max = [bounds.max[0], bounds.max[1], bounds.max[2]];
    this.dissipation = dissipation;
    this.nodes = nodes;
    const cells = nx * ny * nz;
    this.density = new Float32Array(cells);
    this.next = new Float32Array(cells);
    this.u = new Float32Array(cells);
    this.v = new Float32Array(cells);
    this.w = new Float32Array(cells);
  }

  get cellVolume(): number {
    return this.h[0] * this.h[1] * this.h[2];
  }

  /** Sample `field` on the velocity nodes and interpolate it to the cell centres. */
  sampleVelocity(field: VelocityField): void {
    if (field.dim !== 3) throw new RangeError(`the 3D smoke needs a 3D field, got ${field.dim}D`);
    const grid = VelocityGrid.sample(field, { min: this.min, max: this.max }, this.nodes);
    this.maxSpeed = grid.maxSpeed;
    const out = new Float64Array(3);
    let c = 0;
    for (let k = 0; k < this.nz; k++) {
      const z = this.min[2] + (k + 0.5) * this.h[2];
      for (let j = 0; j < this.ny; j++) {
        const y = this.min[1] + (j + 0.5) * this.h[1];
        for (let i = 0; i < this.nx; i++, c++) {
          grid.at(this.min[0] + (i + 0.5) * this.h[0], y, z, out);
          this.u[c] = out[0] / this.h[0];
          this.v[c] = out[1] / this.h[1];
          this.w[c] = out[2] / this.h[2];
        }
      }
    }
  }

  clearVelocity(): void {
    this.u.fill(0);
    this.v.fill(0);
    this.w.fill(0);
    this.maxSpeed = 0;
  }

  addPuff(puff: SmokeSource): void {
    checkSource('puff', puff, 3);
    addStamp(this.density, this.stamp(puff), puff.amount);
  }

  setEmitter(emitter: SmokeSource | null): void {
    if (emitter) checkSource('emitter', emitter, 3);
    this.emitter = emitter ? { source: emitter, stamp: this.stamp(emitter) } : null;
  }

  get emitting(): SmokeSource | null {
    return this.emitter?.source ?? null;
  }

  /** Advance by `dt`: advect, dissipate, then the emitter adds rate * dt of mass. */
  step(dt: number): void {
    if (!(dt >= 0 && Number.isFinite(dt)))
      throw new RangeError(`dt must be a finite number >= 0, got ${dt}`);
    const { nx, ny, nz, u, v, w, density, next } = this;
    const keep = this.dissipation > 0 ? Math.exp(-this.dissipation * dt) : 1;
    const half = 0.5 * dt;
    const sy = nx;
    const sz = nx * ny;
    let c = 0;
    for (let k = 0; k < nz; k++) {
      for (let j = 0; j < ny; j++) {
        for (let i = 0; i < nx; i++, c++) {
          // the midpoint, clamped to the cell centres: the velocity there (trilinear, once)
          let fi = i - half * u[c];
          let fj = j - half * v[c];
          let fk = k - half * w[c];
          fi = fi < 0 ? 0 : fi > nx - 1 ? nx - 1 : fi;
          fj = fj < 0 ? 0 : fj > ny - 1 ? ny - 1 : fj;
          fk = fk < 0 ? 0 : fk > nz - 1 ? nz - 1 : fk;
          const i0 = fi >= nx - 1 ? nx - 2 : Math.floor(fi);
          const j0 = fj >= ny - 1 ? ny - 2 : Math.floor(fj);
          const k0 = fk >= nz - 1 ? nz - 2 : Math.floor(fk);
          const tx = fi - i0;
          const ty = fj - j0;
          const tz = fk - k0;
          const o = k0 * sz + j0 * sy + i0;
          const w000 = (1 - tx) * (1 - ty) * (1 - tz);
          const w100 = tx * (1 - ty) * (1 - tz);
          const w010 = (1 - tx) * ty * (1 - tz);
          const w110 = tx * ty * (1 - tz);
          const w001 = (1 - tx) * (1 - ty) * tz;
          const w101 = tx * (1 - ty) * tz;
          const w011 = (1 - tx) * ty * tz;
          const w111 = tx * ty * tz;
          const o1 = o + sy;
          const o2 = o + sz;
          const o3 = o2 + sy;
          const mu =
            w000 * u[o] + w100 * u[o + 1] + w010 * u[o1] + w110 * u[o1 + 1] +
            w001 * u[o2] + w101 * u[o2 + 1] + w011 * u[o3] + w111 * u[o3 + 1];
          const mv =
            w000 * v[o] + w100 * v[o + 1] + w010 * v[o1] + w110 * v[o1 + 1] +
            w001 * v[o2] + w101 * v[o2 + 1] + w011 * v[o3] + w111 * v[o3 + 1];
          const mw =
            w000 * w[o] + w100 * w[o + 1] + w010 * w[o1] + w110 * w[o1 + 1] +
            w001 * w[o2] + w101 * w[o2 + 1] + w011 * w[o3] + w111 * w[o3 + 1];
          next[c] = keep * this.densityAt(i - dt * mu, j - dt * mv, k - dt * mw);
        }
      }
    }
    this.density = next;
    this.next = density;
    if (this.emitter) addStamp(this.density, this.emitter.stamp, this.emitter.source.amount * dt);
    this.steps += 1;
    this.time += dt;
  }

  reset(): void {
    this.density.fill(0);
    this.steps = 0;
    this.time = 0;
  }

  get total(): number {
    return massOf(this.asDensityGrid());
  }

  get peak(): number {
    return peakOf(this.density);
  }

  /** Mass-weighted mean position, or null when empty. */
  centroid(): [number, number, number] | null {
    return centroidOf(this.asDensityGrid()) as [number, number, number] | null;
  }

  /** The density as a densityGrid.ts grid (the same array, not a copy). */
  private asDensityGrid(): DensityGrid {
    const shape: [number, number, number] = [this.nx, this.ny, this.nz];
    return { dim: 3, shape, min: this.min, max: this.max, data: this.density };
  }

  /** Trilinear density at cell coordinates, zero beyond the grid. */
  private densityAt(fi: number, fj: number, fk: number): number {
    const { nx, ny, nz, density: f } = this;
    const i0 = Math.floor(fi);
    const j0 = Math.floor(fj);
    const k0 = Math.floor(fk);
    const tx = fi - i0;
    const ty = fj - j0;
    const tz = fk - k0;
    const sy = nx;
    const sz = nx * ny;
    if (i0 >= 0 && j0 >= 0 && k0 >= 0 && i0 < nx - 1 && j0 < ny - 1 && k0 < nz - 1) {
      const o = k0 * sz + j0 * sy + i0;
      const a = (1 - tx) * f[o] + tx * f[o + 1];
      const b = (1 - tx) * f[o + sy] + tx * f[o + sy + 1];
      const c = (1 - tx) * f[o + sz] + tx * f[o + sz + 1];
      const d = (1 - tx) * f[o + sz + sy] + tx * f[o + sz + sy + 1];
      return (1 - tz) * ((1 - ty) * a + ty * b) + tz * ((1 - ty) * c + ty * d);
    }
    if (i0 < -1 || j0 < -1 || k0 < -1 || i0 >= nx || j0 >= ny || k0 >= nz) return 0;
    // by the faces: the corners outside read zero
    let sum = 0;
    for (let dk = 0; dk < 2; dk++) {
      const kk = k0 + dk;
      if (kk < 0 || kk >= nz) continue;
      for (let dj = 0; dj < 2; dj++) {
        const jj = j0 + dj;
        if (jj < 0 || jj >= ny) continue;
        for (let di = 0; di < 2; di++) {
          const ii = i0 + di;
          if (ii < 0 || ii >= nx) continue;
          const weight = (di ? tx : 1 - tx) * (dj ? ty : 1 - ty) * (dk ? tz : 1 - tz);
          sum += weight * f[kk * sz + jj * sy + ii];
        }
      }
    }
    return sum;
  }

  /** The cells within 3 radii of the source, weighted exp(-r^2 / 2 radius^2), unit mass. */
  private stamp(source: SmokeSource): Stamp {
    const reach = 3 * source.radius;
    const lo = [0, 1, 2].map((a) =>
      Math.max(0, Math.floor((source.position[a] - reach - this.min[a]) / this.h[a])),
    );
    const counts = [this.nx, this.ny, this.nz];
    const hi = [0, 1, 2].map((a) =>
      Math.min(counts[a] - 1, Math.ceil((source.position[a] + reach - this.min[a]) / this.h[a])),
    );
    const cells: number[] = [];
    const weights: number[] = [];
    let sum = 0;
    const inv = 1 / (2 * source.radius * source.radius);
    for (let k = lo[2]; k <= hi[2]; k++)
      for (let j = lo[1]; j <= hi[1]; j++)
        for (let i = lo[0]; i <= hi[0]; i++) {
          const p = [i, j, k].map((q, a) => this.min[a] + (q + 0.5) * this.h[a]);
          const r2 = p.reduce((s, x, a) => s + (x - source.position[a]) ** 2, 0);
          if (r2 > reach * reach) continue;
          const wgt = Math.exp(-r2 * inv);
          cells.push((k * this.ny + j) * this.nx + i);
          weights.push(wgt);
          sum += wgt;
        }
    // a blob smaller than a cell still lands in its cell
    const inside = [0, 1, 2].every(
      (a) => source.position[a] >= this.min[a] && source.position[a] <= this.max[a],
    );
    if (sum === 0 && inside) {
      const [i, j, k] = [0, 1, 2].map((a) =>
        Math.min(counts[a] - 1, Math.floor((source.position[a] - this.min[a]) / this.h[a])),
      );
      cells.push((k * this.ny + j) * this.nx + i);
      weights.push(1);
      sum = 1;
    }
    const scale = sum > 0 ? 1 / (sum * this.cellVolume) : 0;
    return { cells: Int32Array.from(cells), weights: Float32Array.from(weights, (x) => x * scale) };
  }

}
