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

/** Above this many particles (own and generated together) the glyphs thin out. */
export const THIN_GLYPHS_ABOVE = 300;

/** Which glyphs are drawn (the scene panel's toggles; frames are drawn by the frame layer). */
export interface GlyphToggles {
  readonly dots: boolean;
  readonly sigma: boolean;
  readonly arrows: boolean;
}

/** How the glyphs of `count` particles are drawn. */
export interface GlyphDetail {
  /** Dots for every particle (else only for the selected and hovered ones). */
  readonly dots: boolean;
  /** Sigma discs or spheres for every particle (else only for the selected and hovered). */
  readonly sigma: boolean;
  /** Momentum arrows for every particle (else only for the selected and hovered). */
  readonly arrows: boolean;
  /** Factor on the dot sizes: small dots when thinned, so the lines stay visible. */
  readonly dotScale: number;
  readonly thinned: boolean;
}

/**
 * The glyphs drawn for `count` particles under `toggles`: what is toggled off is drawn for the
 * selected and hovered particles only, and past THIN_GLYPHS_ABOVE particles the discs and arrows
 * too (small dots only), so that a field of a thousand particles still shows its lines.
 */
export function glyphDetail(count: number, toggles: GlyphToggles): GlyphDetail {
  const thinned = count > THIN_GLYPHS_ABOVE;
  return {
    dots: toggles.dots,
    sigma: toggles.sigma && !thinned,
    arrows: toggles.arrows && !thinned,
    dotScale: thinned ? 0.4 : 1,
    thinned,
  };
}
