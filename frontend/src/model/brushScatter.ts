/**
 * The brush's scatter: N extra particles placed uniformly at random in the disc of the brush
 * radius around the stroke's start (in 3D, the disc on the drawing plane: the stroke's own
 * plane). The generator is seeded, so the same seed, count and radius give the same particles.
 */

export interface ScatterOptions {
  /** How many particles (0: no scatter). */
  readonly count: number;
  readonly radius: number;
  /** Seed of the random positions (an integer). */
  readonly seed: number;
}

/** mulberry32: a small, seedable generator of uniform numbers in [0, 1). */
export function seededRandom(seed: number): () => number {
  let state = seed >>> 0;
  return () => {
    state = (state + 0x6d2b79f5) >>> 0;
    let t = state;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** The most particles a scatter places (each one moves with the others on every step). */
export const MAX_SCATTER = 64;

/** Checks the options, naming the field and the value. */
export function checkScatter(options: ScatterOptions): void {
  const { count, radius, seed } = options;
  if (!(Number.isInteger(count) && count >= 0 && count <= MAX_SCATTER))
    throw new RangeError(`Scatter N must be a whole number from 0 to ${MAX_SCATTER}, got ${count}`);
  if (count > 0 && !(radius > 0 && Number.isFinite(radius)))
    throw new RangeError(`the brush radius must be > 0, got ${radius}`);
  if (!Number.isInteger(seed)) throw new RangeError(`the seed must be an integer, got ${seed}`);
}

/** `count` points within `radius` of `centre` (a disc in its first two axes). */
export function scatterPositions(centre: readonly number[], options: ScatterOptions): number[][] {
  checkScatter(options);
  const random = seededRandom(options.seed);
  return Array.from({ length: options.count }, () => {
    // sqrt: uniform over the disc's area, not crowded at its centre
    const r = options.radius * Math.sqrt(random());
    const angle = 2 * Math.PI * random();
    const point = [...centre];
    point[0] += r * Math.cos(angle);
    point[1] += r * Math.sin(angle);
    return point;
  });
}
