/**
 * A scalar (density) on a cell-centred grid over a 2D or 3D box, x fastest: cell (i, j, k) holds
 * data[(k * ny + j) * nx + i] at min + (i + 0.5, j + 0.5, k + 0.5) * h (nz = 1 in 2D). Its mass,
 * centroid, a clamped multilinear sample and a block-averaged smaller copy (plain TypeScript).
 */

export interface DensityGrid {
  readonly dim: 2 | 3;
  /** Cells per axis, [nx, ny, nz] (nz = 1 in 2D). */
  readonly shape: readonly [number, number, number];
  readonly min: readonly number[];
  readonly max: readonly number[];
  readonly data: Float32Array;
}

/** Cell sizes per axis (1 along z in 2D). */
export function cellSize(grid: DensityGrid): [number, number, number] {
  const h = (i: number) => (i < grid.dim ? (grid.max[i] - grid.min[i]) / grid.shape[i] : 1);
  return [h(0), h(1), h(2)];
}

/** Cell area (2D) or volume (3D). */
export function cellMeasure(grid: DensityGrid): number {
  const [hx, hy, hz] = cellSize(grid);
  return hx * hy * hz;
}

/** A grid's checks: shape, box and data length agree. */
export function checkGrid(grid: DensityGrid): void {
  const { dim, shape, min, max, data } = grid;
  if (dim !== 2 && dim !== 3) throw new RangeError(`dim must be 2 or 3, got ${dim}`);
  if (min.length !== dim || max.length !== dim || !min.every((lo, i) => lo < max[i]))
    throw new RangeError(`bounds must be ${dim}D with min < max, got ${min} .. ${max}`);
  if (!shape.every((n) => Number.isInteger(n) && n >= 1) || (dim === 2 && shape[2] !== 1))
    throw new RangeError(`shape must be positive integers (nz = 1 in 2D), got ${shape}`);
  if (data.length !== shape[0] * shape[1] * shape[2])
    throw new RangeError(`data holds ${data.length} values, the shape ${shape} needs more`);
}

/** Sum of the density times the cell measure. */
export function massOf(grid: DensityGrid, data: Float32Array = grid.data): number {
  let sum = 0;
  for (let c = 0; c < data.length; c++) sum += data[c];
  return sum * cellMeasure(grid);
}

/** Mass-weighted mean position (dim numbers), or null when there is no mass. */
export function centroidOf(grid: DensityGrid, data: Float32Array = grid.data): number[] | null {
  const [nx, ny, nz] = grid.shape;
  const h = cellSize(grid);
  let sum = 0;
  const s = [0, 0, 0];
  let c = 0;
  for (let k = 0; k < nz; k++) {
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++, c++) {
        const w = data[c];
        if (w === 0) continue;
        sum += w;
        s[0] += w * i;
        s[1] += w * j;
        s[2] += w * k;
      }
    }
  }
  if (!(sum > 0)) return null;
  return grid.min.map((lo, a) => lo + (s[a] / sum + 0.5) * h[a]);
}

/**
 * Multilinear sample at fractional cell coordinates (cell centres at integers), clamped to the
 * border cells: a point outside the grid reads the nearest border sample.
 */
export function sampleClamped(
  data: Float32Array,
  shape: readonly [number, number, number],
  fi: number,
  fj: number,
  fk: number,
): number {
  const [nx, ny, nz] = shape;
  const ci = fi < 0 ? 0 : fi > nx - 1 ? nx - 1 : fi;
  const cj = fj < 0 ? 0 : fj > ny - 1 ? ny - 1 : fj;
  const i0 = Math.min(Math.max(nx - 2, 0), Math.floor(ci));
  const j0 = Math.min(Math.max(ny - 2, 0), Math.floor(cj));
  const tx = ci - i0;
  const ty = cj - j0;
  const i1 = nx > 1 ? 1 : 0;
  const j1 = ny > 1 ? nx : 0;
  if (nz === 1) {
    const k = j0 * nx + i0;
    const bottom = (1 - tx) * data[k] + tx * data[k + i1];
    const top = (1 - tx) * data[k + j1] + tx * data[k + j1 + i1];
    return (1 - ty) * bottom + ty * top;
  }
  const ck = fk < 0 ? 0 : fk > nz - 1 ? nz - 1 : fk;
  const k0 = Math.min(nz - 2, Math.floor(ck));
  const tz = ck - k0;
  const k1 = nx * ny;
  const k = (k0 * ny + j0) * nx + i0;
  const plane = (o: number) => {
    const bottom = (1 - tx) * data[o] + tx * data[o + i1];
    const top = (1 - tx) * data[o + j1] + tx * data[o + j1 + i1];
    return (1 - ty) * bottom + ty * top;
  };
  return (1 - tz) * plane(k) + tz * plane(k + k1);
}

/**
 * A smaller copy with at most `most` cells per axis over the same box, each cell the mean of the
 * input cells whose centres it covers (mass kept up to the blocks' uneven sizes); the grid itself
 * when it is small enough.
 */
export function downsample(grid: DensityGrid, most: number): DensityGrid {
  if (!(Number.isInteger(most) && most >= 1))
    throw new RangeError(`most must be an integer >= 1, got ${most}`);
  if (grid.shape.every((n) => n <= most)) return grid;
  const [nx, ny, nz] = grid.shape;
  const out = grid.shape.map((n) => Math.min(n, most)) as [number, number, number];
  const [ox, oy] = out;
  const sums = new Float64Array(out[0] * out[1] * out[2]);
  const counts = new Uint32Array(sums.length);
  const block = (i: number, n: number, o: number) => Math.floor(((i + 0.5) * o) / n);
  let c = 0;
  for (let k = 0; k < nz; k++) {
    const ok = block(k, nz, out[2]);
    for (let j = 0; j < ny; j++) {
      const oj = block(j, ny, oy);
      for (let i = 0; i < nx; i++, c++) {
        const o = (ok * oy + oj) * ox + block(i, nx, ox);
        sums[o] += grid.data[c];
        counts[o] += 1;
      }
    }
  }
  const data = Float32Array.from(sums, (s, o) => (counts[o] > 0 ? s / counts[o] : 0));
  return { dim: grid.dim, shape: out, min: [...grid.min], max: [...grid.max], data };
}
