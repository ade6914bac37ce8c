/**
 * The scene document (shared/schema, version 1) as plain data, and pure helpers on it.
 * Documents are treated as immutable: helpers return new objects.
 */
export const SCHEMA_VERSION = 1;

export type Vec2 = [number, number];
export type Vec3 = [number, number, number];
export type Vec = Vec2 | Vec3;

export interface Bounds {
  min: Vec;
  max: Vec;
}

export interface Particle {
  position: Vec;
  sigma: number;
  order: 0 | 1;
  momentum: Vec;
}

export interface SceneDocument {
  schemaVersion: typeof SCHEMA_VERSION;
  dim: 2 | 3;
  kernel: { a: number };
  bounds: Bounds;
  particles: Particle[];
  elements: unknown[];
}

export interface SceneOptions {
  dim?: 2 | 3;
  bounds?: Bounds;
  kernelA?: number;
}

const DEFAULT_BOUNDS_2D: Bounds = { min: [-3, -2], max: [3, 2] };

function checkBounds(bounds: Bounds, dim: number): void {
  if (bounds.min.length !== dim || bounds.max.length !== dim) {
    throw new RangeError(
      `bounds must have ${dim} coordinates, got ${bounds.min.length}/${bounds.max.length}`,
    );
  }
  bounds.min.forEach((lo, i) => {
    const hi = bounds.max[i];
    if (!Number.isFinite(lo) || !Number.isFinite(hi) || !(lo < hi)) {
      throw new RangeError(`bounds.min[${i}] must be < bounds.max[${i}], got ${lo} and ${hi}`);
    }
  });
}

/** A new, empty scene. */
export function createScene(options: SceneOptions = {}): SceneDocument {
  const dim = options.dim ?? 2;
  const bounds = options.bounds ?? DEFAULT_BOUNDS_2D;
  const a = options.kernelA ?? 1;
  checkBounds(bounds, dim);
  if (!(a >= 0 && a <= 1)) throw new RangeError(`kernel a must be in [0, 1], got ${a}`);
  return {
    schemaVersion: SCHEMA_VERSION,
    dim,
    kernel: { a },
    bounds: { min: [...bounds.min] as Vec, max: [...bounds.max] as Vec },
    particles: [],
    elements: [],
  };
}

/** A 0-jet at `position`. */
export function zeroJet(position: Vec, sigma: number, momentum: Vec): Particle {
  if (!(sigma > 0) || !Number.isFinite(sigma))
    throw new RangeError(`sigma must be > 0, got ${sigma}`);
  if (position.length !== momentum.length) {
    throw new RangeError(
      `position and momentum must have the same length, got ${position.length} and ` +
        `${momentum.length}`,
    );
  }
  return { position: [...position] as Vec, sigma, order: 0, momentum: [...momentum] as Vec };
}

/** Whether `point` lies inside `bounds` (boundary included). */
export function containsPoint(bounds: Bounds, point: readonly number[]): boolean {
  return (
    point.length === bounds.min.length &&
    point.every((x, i) => x >= bounds.min[i] && x <= bounds.max[i])
  );
}

/** The same scene with its particle list replaced. */
export function withParticles(scene: SceneDocument, particles: readonly Particle[]): SceneDocument {
  return {
    ...scene,
    particles: particles.map((p) => ({ ...p, position: [...p.position] as Vec })),
  };
}
