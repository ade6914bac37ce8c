/**
 * The editor's live preview of a frame deformed by the scene's flow (plain TypeScript, no DOM):
 * each output cell centre x is traced backward over the edit time T through the sampled field
 * (RK2 midpoint steps of dy/dt = -u(y), at most a node spacing a step) to its preimage y, and the
 * density is read there: d_out(x) = d_in(y), by multilinear interpolation (a preimage outside
 * the frame reads the border cells, as the server's deform does). The server's export uses cubic
 * B-splines and pushes the velocity forward too; this preview carries the density only.
 *
 * Coarse previews trace every `stride`-th cell per axis and interpolate the preimages in between:
 * the flow map is smooth, so a coarse lattice of paths draws the same picture at a fraction of
 * the cost while a drag streams edits in.
 */
import { type DensityGrid, cellSize, checkGrid, massOf, sampleClamped } from './densityGrid';
import type { VelocityGrid } from './velocityGrid';

export interface DeformOptions {
  /** Trace every stride-th cell per axis, interpolate the rest (1: trace every cell). */
  readonly stride?: number;
  /** Most RK2 steps along one path. */
  readonly maxSteps?: number;
}

export interface DeformResult {
  /** The deformed density on the input's grid. */
  readonly density: Float32Array;
  readonly massBefore: number;
  readonly massAfter: number;
  /** (after - before) / |before|; 0 when there is no mass. */
  readonly massChange: number;
  /** Largest |x - y| over the traced paths. */
  readonly maxDisplacement: number;
  readonly steps: number;
  /** Paths traced (cells, or lattice points when coarse). */
  readonly traced: number;
}

export const DEFAULT_MAX_STEPS = 32;

/** Deform `grid` by the flow of `velocity` over `time` (see the module comment). */
export function deformDensity(
  grid: DensityGrid,
  velocity: VelocityGrid,
  time: number,
  options: DeformOptions = {},
): DeformResult {
  checkGrid(grid);
  if (velocity.dim !== grid.dim)
    throw new RangeError(`the field is ${velocity.dim}D but the frame is ${grid.dim}D`);
  if (!Number.isFinite(time)) throw new RangeError(`time must be a finite number, got ${time}`);
  const stride = options.stride ?? 1;
  if (!(Number.isInteger(stride) && stride >= 1))
    throw new RangeError(`stride must be an integer >= 1, got ${stride}`);
  const maxSteps = options.maxSteps ?? DEFAULT_MAX_STEPS;
  if (!(Number.isInteger(maxSteps) && maxSteps >= 1))
    throw new RangeError(`maxSteps must be an integer >= 1, got ${maxSteps}`);
  const massBefore = massOf(grid);
  if (time === 0 || velocity.maxSpeed === 0) {
    return {
      density: grid.data.slice(),
      massBefore,
      massAfter: massBefore,
      massChange: 0,
      maxDisplacement: 0,
      steps: 0,
      traced: 0,
    };
  }
  const steps = Math.min(
    maxSteps,
    Math.max(1, Math.ceil((Math.abs(time) * velocity.maxSpeed) / velocity.spacing)),
  );
  const lattice = latticeOf(grid.shape, stride);
  const { preimages, maxDisplacement } = tracePreimages(grid, velocity, time, steps, lattice);
  const density = resample(grid, lattice, preimages);
  const massAfter = massOf(grid, density);
  return {
    density,
    massBefore,
    massAfter,
    massChange: massBefore !== 0 ? (massAfter - massBefore) / Math.abs(massBefore) : 0,
    maxDisplacement,
    steps,
    traced: lattice.axes.reduce((n, axis) => n * axis.length, 1),
  };
}

/** The cells traced per axis (every stride-th and the last). */
interface Lattice {
  readonly axes: readonly Int32Array[];
}

function latticeOf(shape: readonly [number, number, number], stride: number): Lattice {
  return {
    axes: shape.map((n) => {
      const m = Math.ceil((n - 1) / stride) + 1;
      return Int32Array.from({ length: n === 1 ? 1 : m }, (_, a) => Math.min(a * stride, n - 1));
    }),
  };
}

function tracePreimages(
  grid: DensityGrid,
  velocity: VelocityGrid,
  time: number,
  steps: number,
  lattice: Lattice,
): { preimages: Float64Array; maxDisplacement: number } {
  const d = grid.dim;
  const h = cellSize(grid);
  const [ax, ay, az] = lattice.axes;
  const preimages = new Float64Array(ax.length * ay.length * az.length * 3);
  const dt = time / steps;
  const u = new Float64Array(3);
  let max2 = 0;
  let o = 0;
  for (const k of az) {
    const z0 = d === 3 ? grid.min[2] + (k + 0.5) * h[2] : 0;
    for (const j of ay) {
      const y0 = grid.min[1] + (j + 0.5) * h[1];
      for (const i of ax) {
        const x0 = grid.min[0] + (i + 0.5) * h[0];
        let x = x0;
        let y = y0;
        let z = z0;
        for (let s = 0; s < steps; s++) {
          velocity.at(x, y, z, u);
          const mx = x - 0.5 * dt * u[0];
          const my = y - 0.5 * dt * u[1];
          const mz = d === 3 ? z - 0.5 * dt * u[2] : 0;
          velocity.at(mx, my, mz, u);
          x -= dt * u[0];
          y -= dt * u[1];
          if (d === 3) z -= dt * u[2];
        }
        preimages[o] = x;
        preimages[o + 1] = y;
        preimages[o + 2] = z;
        o += 3;
        max2 = Math.max(max2, (x - x0) ** 2 + (y - y0) ** 2 + (z - z0) ** 2);
      }
    }
  }
  return { preimages, maxDisplacement: Math.sqrt(max2) };
}

/** Per axis, for each cell: the lattice interval it falls in and the weight of its upper end. */
function spans(axis: Int32Array, n: number): { lower: Int32Array; weight: Float64Array } {
  const lower = new Int32Array(n);
  const weight = new Float64Array(n);
  let a = 0;
  for (let i = 0; i < n; i++) {
    if (axis.length === 1) continue;
    while (a < axis.length - 2 && axis[a + 1] <= i) a++;
    lower[i] = a;
    weight[i] = (i - axis[a]) / (axis[a + 1] - axis[a]);
  }
  return { lower, weight };
}

/** Read the input density at each cell's preimage (interpolated from the lattice's). */
function resample(grid: DensityGrid, lattice: Lattice, preimages: Float64Array): Float32Array {
  const [nx, ny, nz] = grid.shape;
  const [ax, ay, az] = lattice.axes;
  const [sx, sy, sz] = [spans(ax, nx), spans(ay, ny), spans(az, nz)];
  const mx = ax.length;
  const my = ay.length;
  const h = cellSize(grid);
  const [x0, y0] = grid.min;
  const z0 = grid.dim === 3 ? grid.min[2] : 0;
  const out = new Float32Array(grid.data.length);
  const p = [0, 0, 0];
  // the 8 (2D: 4) lattice corners around a cell and their weights
  const stepX = mx > 1 ? 3 : 0;
  const stepY = my > 1 ? 3 * mx : 0;
  const stepZ = az.length > 1 ? 3 * mx * my : 0;
  let c = 0;
  for (let k = 0; k < nz; k++) {
    const ck = sz.lower[k];
    const wz = sz.weight[k];
    for (let j = 0; j < ny; j++) {
      const cj = sy.lower[j];
      const wy = sy.weight[j];
      for (let i = 0; i < nx; i++, c++) {
        const ci = sx.lower[i];
        const wx = sx.weight[i];
        const base = ((ck * my + cj) * mx + ci) * 3;
        for (let q = 0; q < 3; q++) {
          const o = base + q;
          const lo =
            (1 - wy) * ((1 - wx) * preimages[o] + wx * preimages[o + stepX]) +
            wy * ((1 - wx) * preimages[o + stepY] + wx * preimages[o + stepY + stepX]);
          if (wz === 0) {
            p[q] = lo;
            continue;
          }
          const o2 = o + stepZ;
          const hi =
            (1 - wy) * ((1 - wx) * preimages[o2] + wx * preimages[o2 + stepX]) +
            wy * ((1 - wx) * preimages[o2 + stepY] + wx * preimages[o2 + stepY + stepX]);
          p[q] = (1 - wz) * lo + wz * hi;
        }
        out[c] = sampleClamped(
          grid.data,
          grid.shape,
          (p[0] - x0) / h[0] - 0.5,
          (p[1] - y0) / h[1] - 0.5,
          (p[2] - z0) / h[2] - 0.5,
        );
      }
    }
  }
  return out;
}
