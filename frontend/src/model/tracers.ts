/**
 * Tracer dots advected through a velocity field (plain TypeScript, no DOM): explicit Runge-Kutta
 * steps (RK2 midpoint or classic RK4) of dx/dt = u(x). A tracer is placed again at a random
 * point of the box when it leaves the box or outlives its lifetime, so the box stays filled.
 * Randomness is seeded (the same seed gives the same dots).
 */

/** Writes u(x) (d numbers, from `offset` of `x`) into `out`. */
export interface VelocityField {
  readonly dim: 2 | 3;
  velocityAt(
    x: ArrayLike<number>,
    out: Float64Array,
    outOffset?: number,
    pointOffset?: number,
  ): Float64Array;
}

export type RkMethod = 'rk2' | 'rk4';

/** Butcher tableaus (explicit): c, a (lower triangle, row per stage), b. */
export const RK_TABLEAUS: Readonly<
  Record<
    RkMethod,
    { c: readonly number[]; a: readonly (readonly number[])[]; b: readonly number[] }
  >
> = {
  rk2: { c: [0, 0.5], a: [[], [0.5]], b: [0, 1] },
  rk4: {
    c: [0, 0.5, 0.5, 1],
    a: [[], [0.5], [0, 0.5], [0, 0, 1]],
    b: [1 / 6, 1 / 3, 1 / 3, 1 / 6],
  },
};

export interface TracerOptions {
  readonly dim: 2 | 3;
  readonly bounds: { readonly min: readonly number[]; readonly max: readonly number[] };
  readonly count: number;
  /** Lifetime of a dot, drawn uniformly from [min, max] (field time). */
  readonly lifetime?: readonly [number, number];
  readonly method?: RkMethod;
  readonly seed?: number;
}

/** mulberry32: a small seeded generator in [0, 1). */
export function seededRandom(seed: number): () => number {
  let t = seed >>> 0;
  return () => {
    t = (t + 0x6d2b79f5) >>> 0;
    let r = Math.imul(t ^ (t >>> 15), 1 | t);
    r = (r + Math.imul(r ^ (r >>> 7), 61 | r)) ^ r;
    return ((r ^ (r >>> 14)) >>> 0) / 4294967296;
  };
}

export class TracerSwarm {
  readonly dim: 2 | 3;
  readonly count: number;
  readonly method: RkMethod;
  /** (count, dim) positions. */
  readonly positions: Float64Array;
  /** Speed |u| at each tracer at the start of the last step. */
  readonly speeds: Float64Array;
  readonly ages: Float64Array;
  readonly lifetimes: Float64Array;
  private readonly min: number[];
  private readonly max: number[];
  private readonly lifetime: readonly [number, number];
  private readonly random: () => number;
  private readonly stages: Float64Array[];
  private readonly stagePoint: Float64Array;
  /** Tracers placed again since construction (left the box or aged). */
  respawned = 0;
  steps = 0;

  constructor(options: TracerOptions) {
    const { dim, bounds, count } = options;
    if (dim !== 2 && dim !== 3) throw new RangeError(`dim must be 2 or 3, got ${dim}`);
    if (!(Number.isInteger(count) && count >= 0))
      throw new RangeError(`count must be an integer >= 0, got ${count}`);
    if (
      bounds.min.length !== dim ||
      bounds.max.length !== dim ||
      !bounds.min.every((lo, i) => lo < bounds.max[i])
    ) {
      throw new RangeError(`bounds must be ${dim}D with min < max, got ${JSON.stringify(bounds)}`);
    }
    const lifetime = options.lifetime ?? [2, 6];
    if (!(lifetime[0] > 0 && lifetime[1] >= lifetime[0]))
      throw new RangeError(
        `lifetime must be [min, max] with 0 < min <= max, got ${JSON.stringify(lifetime)}`,
      );
    this.method = options.method ?? 'rk4';
    if (!(this.method in RK_TABLEAUS))
      throw new RangeError(`method must be rk2 or rk4, got ${JSON.stringify(this.method)}`);
    this.dim = dim;
    this.count = count;
    this.min = [...bounds.min];
    this.max = [...bounds.max];
    this.lifetime = lifetime;
    this.random = seededRandom(options.seed ?? 1);
    this.positions = new Float64Array(count * dim);
    this.speeds = new Float64Array(count);
    this.ages = new Float64Array(count);
    this.lifetimes = new Float64Array(count);
    this.stages = RK_TABLEAUS[this.method].b.map(() => new Float64Array(dim));
    this.stagePoint = new Float64Array(dim);
    for (let k = 0; k < count; k++) {
      this.place(k);
      // staggered, so they do not all respawn together
      this.ages[k] = this.random() * this.lifetimes[k];
    }
  }

  /** Whether (x) of tracer k lies inside the box (boundary included). */
  inside(k: number): boolean {
    const d = this.dim;
    for (let i = 0; i < d; i++) {
      const x = this.positions[k * d + i];
      if (!(x >= this.min[i] && x <= this.max[i])) return false;
    }
    return true;
  }

  /**
   * Advance every tracer by `dt` (field time) with one Runge-Kutta step, age it by `elapsed`
   * (lifetime units; default dt), then respawn those that left the box or aged.
   */
  step(field: VelocityField, dt: number, elapsed = dt): void {
    if (field.dim !== this.dim)
      throw new RangeError(`field.dim must be ${this.dim}, got ${field.dim}`);
    if (!(dt >= 0 && Number.isFinite(dt)))
      throw new RangeError(`dt must be a finite number >= 0, got ${dt}`);
    if (!(elapsed >= 0 && Number.isFinite(elapsed)))
      throw new RangeError(`elapsed must be a finite number >= 0, got ${elapsed}`);
    const d = this.dim;
    const { a, b } = RK_TABLEAUS[this.method];
    const { positions, stages, stagePoint } = this;
    for (let k = 0; k < this.count; k++) {
      const o = k * d;
      for (let st = 0; st < stages.length; st++) {
        for (let i = 0; i < d; i++) {
          let x = positions[o + i];
          for (let j = 0; j < st; j++) x += dt * a[st][j] * stages[j][i];
          stagePoint[i] = x;
        }
        field.velocityAt(stagePoint, stages[st]);
      }
      let speed2 = 0;
      for (let i = 0; i < d; i++) {
        let dx = 0;
        for (let st = 0; st < stages.length; st++) dx += b[st] * stages[st][i];
        positions[o + i] += dt * dx;
        speed2 += stages[0][i] * stages[0][i];
      }
      this.speeds[k] = Math.sqrt(speed2);
      this.ages[k] += elapsed;
      if (this.ages[k] > this.lifetimes[k] || !this.inside(k)) {
        this.place(k);
        this.respawned += 1;
      }
    }
    this.steps += 1;
  }

  private place(k: number): void {
    const d = this.dim;
    for (let i = 0; i < d; i++)
      this.positions[k * d + i] = this.min[i] + this.random() * (this.max[i] - this.min[i]);
    this.ages[k] = 0;
    this.lifetimes[k] = this.lifetime[0] + this.random() * (this.lifetime[1] - this.lifetime[0]);
  }
}
