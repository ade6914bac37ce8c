/**
 * A simulation frame as the editor's backdrop shows it: the frame's box and grid, which arrays it
 * holds, and one scalar on its cell-centred grid (the density; else another scalar; else the
 * speed |u|), from the arrays of an NPZ frame (jetsolve's keys: `velocity` (NX, NY[, NZ], d),
 * `density` and other scalars (NX, NY[, NZ]), `bounds_min`, `bounds_max`; 'ij' order). Plain
 * TypeScript: the NPZ reading is model/npzArchive.ts.
 */
import type { DensityGrid } from './densityGrid';
import type { NpyArray } from './npzArchive';

export interface SimulationFrame {
  readonly dim: 2 | 3;
  /** Cells per axis as in the file (dim numbers). */
  readonly resolution: readonly number[];
  readonly hasVelocity: boolean;
  /** The scalars' names (density first when present). */
  readonly scalars: readonly string[];
  /** What the backdrop shows: a scalar's name, or 'speed' when there is none. */
  readonly shown: string;
  readonly grid: DensityGrid;
}

const RESERVED = new Set([
  'velocity',
  'bounds_min',
  'bounds_max',
  'sampling',
  'format_version',
  'axis_order',
  'up_axis',
  'handedness',
  'units',
]);

export class FrameError extends Error {}

/** The frame of an NPZ archive's arrays; refuses what jetsolve's reader refuses. */
export function frameFromNpz(arrays: ReadonlyMap<string, NpyArray>): SimulationFrame {
  const lo = arrays.get('bounds_min');
  const hi = arrays.get('bounds_max');
  if (!lo || !hi) throw new FrameError('no bounds_min / bounds_max: the box of the samples');
  const dim = lo.data.length;
  if ((dim !== 2 && dim !== 3) || hi.data.length !== dim)
    throw new FrameError(`bounds must be 2 or 3 numbers each, got ${lo.data} and ${hi.data}`);
  const min = Array.from(lo.data);
  const max = Array.from(hi.data);
  if (!min.every((v, i) => Number.isFinite(v) && Number.isFinite(max[i]) && v < max[i]))
    throw new FrameError(`bounds_max must exceed bounds_min on every axis: ${min} .. ${max}`);
  const velocity = arrays.get('velocity');
  let resolution: number[] | null = null;
  if (velocity) {
    if (velocity.shape.length !== dim + 1 || velocity.shape[dim] !== dim)
      throw new FrameError(`velocity must have shape (*resolution, ${dim}), got ${velocity.shape}`);
    resolution = velocity.shape.slice(0, dim);
    checkFinite('velocity', velocity.data);
  }
  const scalars: string[] = [];
  for (const [name, array] of arrays) {
    if (RESERVED.has(name)) continue;
    if (array.shape.length !== dim)
      throw new FrameError(`array ${name} of shape (${array.shape}) is not on the ${dim}D grid`);
    if (resolution && !array.shape.every((n, i) => n === resolution![i]))
      throw new FrameError(
        `scalar ${name} has shape (${array.shape}) but the grid is (${resolution})`,
      );
    resolution = [...array.shape];
    checkFinite(`scalar ${name}`, array.data);
    scalars.push(name);
  }
  if (!resolution) throw new FrameError('the frame holds neither a velocity nor a density');
  if (!resolution.every((n) => n >= 1)) throw new FrameError(`an empty grid (${resolution})`);
  scalars.sort((a, b) => Number(b === 'density') - Number(a === 'density'));
  const shown = scalars[0] ?? 'speed';
  const values = scalars[0] ? arrays.get(scalars[0])!.data : speeds(velocity!.data, dim);
  const shape: [number, number, number] = [resolution[0], resolution[1], resolution[2] ?? 1];
  return {
    dim,
    resolution,
    hasVelocity: velocity !== undefined,
    scalars,
    shown,
    grid: { dim, shape, min, max, data: xFastest(values, shape) },
  };
}

function checkFinite(what: string, values: Float64Array): void {
  const bad = values.findIndex((v) => !Number.isFinite(v));
  if (bad >= 0) throw new FrameError(`${what} holds NaN or infinity (at flat index ${bad})`);
}

function speeds(velocity: Float64Array, dim: number): Float64Array {
  const out = new Float64Array(velocity.length / dim);
  for (let c = 0; c < out.length; c++) {
    let s = 0;
    for (let i = 0; i < dim; i++) s += velocity[c * dim + i] ** 2;
    out[c] = Math.sqrt(s);
  }
  return out;
}

/** 'ij' C order (x slowest) to the grid's order (x fastest). */
function xFastest(values: Float64Array, shape: readonly [number, number, number]): Float32Array {
  const [nx, ny, nz] = shape;
  const out = new Float32Array(nx * ny * nz);
  let c = 0;
  for (let i = 0; i < nx; i++)
    for (let j = 0; j < ny; j++)
      for (let k = 0; k < nz; k++, c++) out[(k * ny + j) * nx + i] = values[c];
  return out;
}
