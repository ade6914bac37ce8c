/** What a particle glyph shows (pure): centre, arrow, sigma, vorticity sign. */
import type { Particle } from '../model/generated/scene';

export interface Glyph {
  readonly position: [number, number, number];
  /** Momentum (free) or target velocity (constrained), z = 0 in 2D; null when zero. */
  readonly arrow: [number, number, number] | null;
  readonly sigma: number;
  /** Sign of the spin of the matrix part: +1 (red), -1 (blue), 0 (none / 0-jet). */
  readonly spin: -1 | 0 | 1;
}

const pad = (v: readonly number[]): [number, number, number] => [v[0], v[1], v[2] ?? 0];

/**
 * Vorticity sign of a matrix G (G[i][l] = du_i/dx_l): in 2D the sign of G10 - G01; in 3D the
 * sign of the vorticity along `axis` (the arrow, else z).
 */
export function spinSign(
  matrix: readonly (readonly number[])[] | undefined,
  axis: readonly number[] | null,
  tolerance = 1e-9,
): -1 | 0 | 1 {
  if (!matrix) return 0;
  let s: number;
  if (matrix.length === 2) s = matrix[1][0] - matrix[0][1];
  else {
    const w = [
      matrix[2][1] - matrix[1][2],
      matrix[0][2] - matrix[2][0],
      matrix[1][0] - matrix[0][1],
    ];
    const a = axis && Math.hypot(...axis) > 0 ? axis : [0, 0, 1];
    s = w[0] * a[0] + w[1] * a[1] + w[2] * a[2];
  }
  return s > tolerance ? 1 : s < -tolerance ? -1 : 0;
}

export function glyphOf(particle: Particle): Glyph {
  const v = particle.targetVelocity ?? particle.momentum;
  const arrow = v && Math.hypot(...v) > 0 ? pad(v) : null;
  const matrix = particle.targetGradient ?? particle.mu;
  return {
    position: pad(particle.position),
    arrow,
    sigma: particle.sigma,
    spin: spinSign(matrix, v ?? null),
  };
}
