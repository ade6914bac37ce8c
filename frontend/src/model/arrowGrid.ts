/**
 * Where the arrow glyphs go and what they show (pure): cell centres of a regular grid over the
 * 2D box, or over the x/y extent of the 3D box on the slice plane z = const, with the field's
 * velocity at each. Arrow length is proportional to speed (the fastest arrow fills `fill` of a
 * cell); colour runs over speed / max speed.
 */
import type { VelocityField } from './tracers';

export interface ArrowGridOptions {
  readonly bounds: { readonly min: readonly number[]; readonly max: readonly number[] };
  /** Arrows along the longer side of the box (the other side keeps the cells square). */
  readonly along?: number;
  /** z of the slice plane (3D only). */
  readonly planeZ?: number;
  /** Fraction of a cell the fastest arrow spans. */
  readonly fill?: number;
}

export interface ArrowSamples {
  readonly count: number;
  /** (count, 3) arrow centres (z = 0 in 2D). */
  readonly positions: Float32Array;
  /** (count, 3) velocities (z = 0 in 2D). */
  readonly vectors: Float32Array;
  /** (count) |u|. */
  readonly speeds: Float32Array;
  readonly maxSpeed: number;
  /** Side of a grid cell. */
  readonly cell: number;
  /** Scene units of arrow length per unit of speed. */
  readonly lengthPerSpeed: number;
}

/** Grid cell centres (count, 3) over the box's x/y extent at z = planeZ (0 in 2D). */
export function arrowGridPoints(
  bounds: ArrowGridOptions['bounds'],
  along = 24,
  planeZ = 0,
): { points: Float32Array; cell: number; nx: number; ny: number } {
  if (!(Number.isInteger(along) && along >= 1))
    throw new RangeError(`along must be an integer >= 1, got ${along}`);
  const wx = bounds.max[0] - bounds.min[0];
  const wy = bounds.max[1] - bounds.min[1];
  if (!(wx > 0 && wy > 0))
    throw new RangeError(`bounds must have min < max, got ${JSON.stringify(bounds)}`);
  const cell = Math.max(wx, wy) / along;
  const nx = Math.max(1, Math.round(wx / cell));
  const ny = Math.max(1, Math.round(wy / cell));
  const points = new Float32Array(nx * ny * 3);
  let k = 0;
  for (let j = 0; j < ny; j++) {
    for (let i = 0; i < nx; i++) {
      points[k++] = bounds.min[0] + ((i + 0.5) * wx) / nx;
      points[k++] = bounds.min[1] + ((j + 0.5) * wy) / ny;
      points[k++] = planeZ;
    }
  }
  return { points, cell: Math.min(wx / nx, wy / ny), nx, ny };
}

export function sampleArrows(field: VelocityField, options: ArrowGridOptions): ArrowSamples {
  const { points, cell } = arrowGridPoints(
    options.bounds,
    options.along ?? 24,
    options.planeZ ?? 0,
  );
  const fill = options.fill ?? 0.9;
  const count = points.length / 3;
  const d = field.dim;
  const x = new Float64Array(d);
  const u = new Float64Array(d);
  const vectors = new Float32Array(count * 3);
  const speeds = new Float32Array(count);
  let maxSpeed = 0;
  for (let k = 0; k < count; k++) {
    for (let i = 0; i < d; i++) x[i] = points[k * 3 + i];
    field.velocityAt(x, u);
    let s2 = 0;
    for (let i = 0; i < d; i++) {
      vectors[k * 3 + i] = u[i];
      s2 += u[i] * u[i];
    }
    speeds[k] = Math.sqrt(s2);
    if (speeds[k] > maxSpeed) maxSpeed = speeds[k];
  }
  return {
    count,
    positions: points,
    vectors,
    speeds,
    maxSpeed,
    cell,
    lengthPerSpeed: maxSpeed > 0 ? (fill * cell) / maxSpeed : 0,
  };
}
