/**
 * Pure edits of one particle that keep it schema-valid: changing order or mode adds the fields
 * the new kind needs (zero vectors / matrices) and drops the ones it must not have.
 */
import type { Particle } from './generated/scene';

export type Vec = number[];
export type Mat = number[][];
export type ParticleMode = 'free' | 'constrained';

export type ParticleChange =
  | { readonly field: 'order'; readonly value: 0 | 1 }
  | { readonly field: 'sigma'; readonly value: number }
  | { readonly field: 'mode'; readonly value: ParticleMode }
  | { readonly field: 'position' | 'momentum' | 'targetVelocity'; readonly value: Vec }
  | { readonly field: 'mu' | 'targetGradient'; readonly value: Mat };

export type ParticleField = ParticleChange['field'];

export const zeros = (d: number): number[] => Array.from({ length: d }, () => 0);
export const zeroMatrix = (d: number): number[][] => Array.from({ length: d }, () => zeros(d));

/** Check a d-vector of finite numbers (a copy is returned). */
export function checkVector(name: string, value: readonly number[], dim: number): number[] {
  if (!Array.isArray(value) || value.length !== dim || !value.every(Number.isFinite)) {
    throw new RangeError(`${name} must be ${dim} finite numbers, got ${JSON.stringify(value)}`);
  }
  return [...value];
}

/** Check a d x d matrix of finite numbers (a copy is returned). */
export function checkMatrix(
  name: string,
  value: readonly (readonly number[])[],
  dim: number,
): number[][] {
  if (
    !Array.isArray(value) ||
    value.length !== dim ||
    !value.every((row) => Array.isArray(row) && row.length === dim && row.every(Number.isFinite))
  ) {
    throw new RangeError(
      `${name} must be a ${dim}x${dim} matrix of finite numbers, got ${JSON.stringify(value)}`,
    );
  }
  return value.map((row) => [...row]);
}

export function particleMode(particle: Particle): ParticleMode {
  return particle.targetVelocity !== undefined ? 'constrained' : 'free';
}

/** A free 0-jet. */
export function freeParticle(
  position: readonly number[],
  sigma: number,
  momentum: readonly number[],
): Particle {
  if (!(sigma > 0 && Number.isFinite(sigma)))
    throw new RangeError(`sigma must be > 0, got ${sigma}`);
  const dim = position.length;
  return {
    position: checkVector('position', position, dim) as Particle['position'],
    sigma,
    order: 0,
    momentum: checkVector('momentum', momentum, dim) as Particle['momentum'],
  };
}

/** Give `particle` exactly the fields its order and mode call for, keeping what it has. */
function normalise(particle: Particle, dim: number, mode: ParticleMode): Particle {
  const { momentum, mu, targetVelocity, targetGradient, ...common } = particle;
  const out: Particle = { ...common };
  if (mode === 'free') {
    out.momentum = momentum ?? (zeros(dim) as Particle['momentum']);
    if (particle.order === 1) out.mu = mu ?? (zeroMatrix(dim) as Particle['mu']);
  } else {
    out.targetVelocity = targetVelocity ?? (zeros(dim) as Particle['targetVelocity']);
    if (particle.order === 1)
      out.targetGradient = targetGradient ?? (zeroMatrix(dim) as Particle['targetGradient']);
  }
  return out;
}

/**
 * The particle after `change`, in a scene of dimension `dim`; refuses fields its mode or order does
 * not have.
 */
export function applyParticleChange(
  particle: Particle,
  dim: number,
  change: ParticleChange,
): Particle {
  const mode = particleMode(particle);
  switch (change.field) {
    case 'order':
      if (change.value !== 0 && change.value !== 1)
        throw new RangeError(`order must be 0 or 1, got ${change.value}`);
      return normalise({ ...particle, order: change.value }, dim, mode);
    case 'mode':
      if (change.value !== 'free' && change.value !== 'constrained') {
        throw new RangeError(
          `mode must be "free" or "constrained", got ${JSON.stringify(change.value)}`,
        );
      }
      if (change.value === mode) return particle;
      // the other kind's fields are dropped (momentum is solved for constrained particles)
      return normalise(
        {
          position: particle.position,
          sigma: particle.sigma,
          order: particle.order,
          ...pick(particle),
        },
        dim,
        change.value,
      );
    case 'sigma':
      if (!(change.value > 0 && Number.isFinite(change.value)))
        throw new RangeError(`sigma must be > 0, got ${change.value}`);
      return { ...particle, sigma: change.value };
    case 'position':
      return {
        ...particle,
        position: checkVector('position', change.value, dim) as Particle['position'],
      };
    case 'momentum':
    case 'targetVelocity': {
      const wanted: ParticleMode = change.field === 'momentum' ? 'free' : 'constrained';
      if (mode !== wanted)
        throw new RangeError(`${change.field} is only allowed on a ${wanted} particle`);
      return { ...particle, [change.field]: checkVector(change.field, change.value, dim) };
    }
    case 'mu':
    case 'targetGradient': {
      const wanted: ParticleMode = change.field === 'mu' ? 'free' : 'constrained';
      if (mode !== wanted)
        throw new RangeError(`${change.field} is only allowed on a ${wanted} particle`);
      if (particle.order !== 1)
        throw new RangeError(`${change.field} is only allowed on a 1-jet (order 1)`);
      return { ...particle, [change.field]: checkMatrix(change.field, change.value, dim) };
    }
    default:
      throw new RangeError(
        `unknown particle field ${JSON.stringify((change as { field: unknown }).field)}`,
      );
  }
}

function pick(particle: Particle): Pick<Particle, 'id' | 'element' | 'name'> {
  const out: Pick<Particle, 'id' | 'element' | 'name'> = {};
  if (particle.id !== undefined) out.id = particle.id;
  if (particle.element !== undefined) out.element = particle.element;
  if (particle.name !== undefined) out.name = particle.name;
  return out;
}
