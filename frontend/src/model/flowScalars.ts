/**
 * The scalars the flow view colours lines and the slice by: speed, vorticity (2D signed; 3D its
 * magnitude or one component), divergence and the velocity components. Evaluated in the browser
 * from the solved particles (model/jetField.ts: exact closed forms, no finite differences).
 */
import type { JetField } from './jetField';
import { divergence, vorticity2D, vorticity3D } from './vorticity';

export const LINE_COLORINGS = [
  'speed',
  'vorticity',
  'vorticity x',
  'vorticity y',
  'vorticity z',
  'velocity x',
  'velocity y',
  'velocity z',
] as const;
export type LineColoring = (typeof LINE_COLORINGS)[number];

export const SLICE_SCALARS = ['off', 'speed', 'vorticity', 'divergence'] as const;
export type SliceScalar = (typeof SLICE_SCALARS)[number];

/** A scalar that can be evaluated (everything but the slice's 'off'). */
export type FlowScalar = LineColoring | 'divergence';

export interface ScalarInfo {
  /** What the legend calls it. */
  readonly label: string;
  /** Signed values: a diverging ramp centred on zero; else a sequential one from zero. */
  readonly signed: boolean;
  /** Whether it needs the velocity gradient (dearer than the velocity alone). */
  readonly gradient: boolean;
}

/** The scalars that exist in `dim` dimensions (2D: no z components, vorticity is signed). */
export function coloringsFor(dim: 2 | 3): readonly LineColoring[] {
  return dim === 2 ? ['speed', 'vorticity', 'velocity x', 'velocity y'] : LINE_COLORINGS;
}

export function scalarInfo(scalar: FlowScalar, dim: 2 | 3): ScalarInfo {
  switch (scalar) {
    case 'speed':
      return { label: 'speed |u|', signed: false, gradient: false };
    case 'vorticity':
      return dim === 2
        ? { label: 'vorticity ω', signed: true, gradient: true }
        : { label: 'vorticity |ω|', signed: false, gradient: true };
    case 'divergence':
      return { label: 'divergence ∇·u', signed: true, gradient: true };
    case 'vorticity x':
    case 'vorticity y':
    case 'vorticity z':
      return { label: `vorticity ω${scalar.slice(-1)}`, signed: true, gradient: true };
    default:
      return { label: `velocity u${scalar.slice(-1)}`, signed: true, gradient: false };
  }
}

/** A scalar's value from the velocity and gradient at one point (3D-only ones are 0 in 2D). */
export function scalarValue(
  scalar: FlowScalar,
  dim: 2 | 3,
  velocity: ArrayLike<number>,
  gradient: ArrayLike<number>,
): number {
  switch (scalar) {
    case 'speed':
      return dim === 2 ? Math.hypot(velocity[0], velocity[1]) : Math.hypot(...velocity3(velocity));
    case 'velocity x':
      return velocity[0];
    case 'velocity y':
      return velocity[1];
    case 'velocity z':
      return dim === 3 ? velocity[2] : 0;
    case 'divergence':
      return divergence(gradient, dim);
    case 'vorticity':
      if (dim === 2) return vorticity2D(gradient);
      return Math.hypot(...vorticity3D(gradient, scratch));
    default: {
      if (dim === 2) return scalar === 'vorticity z' ? vorticity2D(gradient) : 0;
      vorticity3D(gradient, scratch);
      return scratch['xyz'.indexOf(scalar.slice(-1))];
    }
  }
}

const scratch = new Float64Array(3);
const NONE = new Float64Array(9);
const velocity3 = (v: ArrayLike<number>): [number, number, number] => [v[0], v[1], v[2]];

/** Evaluates one scalar at points, reusing its buffers (one field, many points). */
export class ScalarProbe {
  private readonly velocity: Float64Array;
  private readonly info: ScalarInfo;

  constructor(
    private readonly field: JetField,
    private readonly scalar: FlowScalar,
  ) {
    this.velocity = new Float64Array(field.dim);
    this.info = scalarInfo(scalar, field.dim);
  }

  /** The scalar at `point` (field.dim numbers). */
  at(point: ArrayLike<number>): number {
    const { field } = this;
    if (!this.info.gradient)
      return scalarValue(this.scalar, field.dim, field.velocityAt(point, this.velocity), NONE);
    const { velocity, gradient } = field.sample(point);
    return scalarValue(this.scalar, field.dim, velocity, gradient);
  }
}

/**
 * The scalar at every vertex of `lines`, flat in vertex order. With `every` > 1 it is evaluated
 * at every `every`-th vertex of a line (and its last) and interpolated linearly between: a cheaper
 * colour for large sets, close while those vertices stay well within a sigma of each other.
 */
export function lineScalars(
  probe: ScalarProbe,
  lines: readonly { readonly points: readonly (readonly number[])[] }[],
  every = 1,
  out?: Float32Array,
): Float32Array {
  let total = 0;
  for (const line of lines) total += line.points.length;
  const values = out && out.length >= total ? out : new Float32Array(total);
  let o = 0;
  for (const { points } of lines) {
    const n = points.length;
    let previous = -1;
    for (let k = 0; k < n; k++) {
      if (k % every !== 0 && k !== n - 1) continue;
      values[o + k] = probe.at(points[k]);
      if (previous >= 0 && k - previous > 1) {
        const a = values[o + previous];
        const b = values[o + k];
        for (let m = previous + 1; m < k; m++)
          values[o + m] = a + ((b - a) * (m - previous)) / (k - previous);
      }
      previous = k;
    }
    o += n;
  }
  return values;
}

/**
 * The colour range of `values`: [0, top] for an unsigned scalar, [-top, top] for a signed one,
 * top the `quantile` of |value| (1: the largest; below 1 a few peaks, e.g. at the centre of a
 * spinning jet, do not wash out the rest). 0 when there is nothing but zeros.
 */
export function scalarRange(
  values: ArrayLike<number>,
  count: number,
  signed: boolean,
  quantile = 1,
): [number, number] {
  const magnitudes = new Float32Array(count);
  for (let k = 0; k < count; k++) {
    const v = Math.abs(values[k]);
    magnitudes[k] = Number.isFinite(v) ? v : 0;
  }
  let top = 0;
  if (quantile >= 1) for (const m of magnitudes) top = Math.max(top, m);
  else if (count > 0)
    top = kthSmallest(magnitudes, Math.min(count - 1, Math.floor(quantile * (count - 1))));
  return signed ? [-top, top] : [0, top];
}

/**
 * The k-th smallest of `values` (0-based), as a sort would put it, in linear expected time
 * (quickselect with Hoare's partition; `values` is reordered). The colour ranges ask for it on
 * every batch of a drag, where a sort of every vertex cost more than the rest of the colouring.
 */
export function kthSmallest(values: Float32Array, k: number): number {
  if (!(k >= 0 && k < values.length))
    throw new RangeError(`k must be in [0, ${values.length}), got ${k}`);
  let lo = 0;
  let hi = values.length - 1;
  while (lo < hi) {
    const pivot = medianOf3(values[lo], values[(lo + hi) >> 1], values[hi]);
    let i = lo;
    let j = hi;
    while (i <= j) {
      while (values[i] < pivot) i++;
      while (values[j] > pivot) j--;
      if (i <= j) {
        const t = values[i];
        values[i] = values[j];
        values[j] = t;
        i++;
        j--;
      }
    }
    // [lo, j] <= pivot <= [i, hi]; between them, equal to the pivot
    if (k <= j) hi = j;
    else if (k >= i) lo = i;
    else return values[k];
  }
  return values[k];
}

const medianOf3 = (a: number, b: number, c: number): number =>
  a < b ? (b < c ? b : a < c ? c : a) : a < c ? a : b < c ? c : b;

/** `value` placed on a colour ramp over `range` as t in [0, 1] (clamped; 0.5 or 0 when empty). */
export function unitOf(value: number, range: readonly [number, number]): number {
  const [lo, hi] = range;
  if (!(hi > lo)) return lo < 0 ? 0.5 : 0;
  return Math.min(1, Math.max(0, (value - lo) / (hi - lo)));
}
