/**
 * The recent path of each tracer dot (model/tracers.ts), kept as a ring of its last `length`
 * positions, so the view can draw each dot's trail. A dot placed again (it left the box or aged)
 * starts a new trail where it lands instead of drawing a jump across the box.
 */

export class TracerTrails {
  readonly dim: 2 | 3;
  readonly count: number;
  /** Positions kept per dot, the newest included (>= 2). */
  readonly length: number;
  /** (length, count, dim): slot s holds every dot's position of one step. */
  readonly ring: Float64Array;
  /** Positions recorded per dot since its last start (at most length). */
  readonly filled: Uint16Array;
  /** The slot of the newest positions. */
  head = -1;

  constructor(dim: 2 | 3, count: number, length: number) {
    if (!(Number.isInteger(length) && length >= 2))
      throw new RangeError(`length must be an integer >= 2, got ${length}`);
    this.dim = dim;
    this.count = count;
    this.length = length;
    this.ring = new Float64Array(length * count * dim);
    this.filled = new Uint16Array(count);
  }

  /**
   * Record one step: `positions` (count, dim) and `ages` (a dot whose age went down was placed
   * again). The previous ages are the last ones recorded.
   */
  record(positions: ArrayLike<number>, restarted: (k: number) => boolean): void {
    const { dim, count } = this;
    this.head = (this.head + 1) % this.length;
    const base = this.head * count * dim;
    for (let k = 0; k < count; k++) {
      for (let i = 0; i < dim; i++) this.ring[base + k * dim + i] = positions[k * dim + i];
      this.filled[k] = restarted(k) ? 1 : Math.min(this.length, this.filled[k] + 1);
    }
  }

  /** Position `back` steps before the newest of dot k (0: the newest), into out[at..]. */
  positionAt(k: number, back: number, out: Float32Array, at: number): void {
    const slot = (((this.head - back) % this.length) + this.length) % this.length;
    const o = slot * this.count * this.dim + k * this.dim;
    out[at] = this.ring[o];
    out[at + 1] = this.ring[o + 1];
    out[at + 2] = this.dim === 3 ? this.ring[o + 2] : 0;
  }
}
