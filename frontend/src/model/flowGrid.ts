/**
 * A lattice of grid lines carried by the flow (thesis Fig. 4.1): the box (2D) or the drawing
 * plane's rectangle of the box (3D) crossed by `lines` lines each way, every line sampled at
 * `samples` vertices so it bends smoothly; the vertices are advected by a velocity field with
 * the midpoint rule (RK2), so watching the lattice shows where the field is taking the scene.
 */

/** A velocity field at m points packed (m, dim) (model/jetField.ts's JetField is one). */
export interface VelocityField {
  readonly dim: 2 | 3;
  velocities(points: ArrayLike<number>): Float64Array;
}

export interface LatticeBox {
  readonly min: readonly number[];
  readonly max: readonly number[];
}

/**
 * One RK2 (midpoint) step of every point (packed (m, dim)) in place:
 * x <- x + dt u(x + dt/2 u(x)). dt = 0 leaves the points as they are.
 */
export function advect(points: Float64Array, field: VelocityField, dt: number): void {
  if (dt === 0 || points.length === 0) return;
  const k1 = field.velocities(points);
  const mid = new Float64Array(points.length);
  for (let i = 0; i < points.length; i++) mid[i] = points[i] + 0.5 * dt * k1[i];
  const k2 = field.velocities(mid);
  for (let i = 0; i < points.length; i++) points[i] += dt * k2[i];
}

export class FlowGrid {
  readonly dim: 2 | 3;
  /** Lines each way. */
  readonly lines: number;
  /** Vertices along each line. */
  readonly samples: number;
  /** The vertices, packed (2 lines samples, dim): first the lines of constant y, then x. */
  readonly points: Float64Array;
  /** Where the vertices started (for how far the flow has moved them). */
  readonly rest: Float64Array;

  constructor(
    box: LatticeBox,
    dim: 2 | 3,
    options: { lines?: number; samples?: number; z?: number } = {},
  ) {
    const lines = options.lines ?? 24;
    const samples = options.samples ?? 4 * (lines - 1) + 1;
    if (!(Number.isInteger(lines) && lines >= 2))
      throw new RangeError(`lines must be an integer >= 2, got ${lines}`);
    if (!(Number.isInteger(samples) && samples >= 2))
      throw new RangeError(`samples must be an integer >= 2, got ${samples}`);
    this.dim = dim;
    this.lines = lines;
    this.samples = samples;
    const [x0, y0] = box.min;
    const [x1, y1] = box.max;
    const z = options.z ?? 0;
    const points = new Float64Array(2 * lines * samples * dim);
    let o = 0;
    const put = (x: number, y: number) => {
      points[o] = x;
      points[o + 1] = y;
      if (dim === 3) points[o + 2] = z;
      o += dim;
    };
    const at = (a: number, b: number, k: number, n: number) => a + ((b - a) * k) / (n - 1);
    for (let j = 0; j < lines; j++)
      for (let k = 0; k < samples; k++) put(at(x0, x1, k, samples), at(y0, y1, j, lines));
    for (let j = 0; j < lines; j++)
      for (let k = 0; k < samples; k++) put(at(x0, x1, j, lines), at(y0, y1, k, samples));
    this.points = points;
    this.rest = points.slice();
  }

  /** `steps` RK2 steps of dt through `field`. */
  advance(field: VelocityField, dt: number, steps = 1): void {
    if (field.dim !== this.dim)
      throw new RangeError(`the field is ${field.dim}D, the grid ${this.dim}D`);
    for (let s = 0; s < steps; s++) advect(this.points, field, dt);
  }

  /** Back to the undeformed lattice. */
  reset(): void {
    this.points.set(this.rest);
  }

  /** The largest distance any vertex has moved from where it started. */
  maxDisplacement(): number {
    const d = this.dim;
    let most = 0;
    for (let i = 0; i < this.points.length; i += d) {
      let r2 = 0;
      for (let c = 0; c < d; c++) r2 += (this.points[i + c] - this.rest[i + c]) ** 2;
      most = Math.max(most, r2);
    }
    return Math.sqrt(most);
  }
}
