/**
 * The projection options form as plain data, and its query for `POST /api/projections`: checked
 * here first so that a bad value is named next to the form instead of coming back as a 422.
 */

export type Layout = 'grid' | 'poisson' | 'adaptive';
export type SpacingUnit = 'world' | 'voxels';

/** The form's raw values (numbers as typed; blank means "default"). */
export interface ProjectionForm {
  layout: Layout;
  particles: string;
  spacing: string;
  spacingUnit: SpacingUnit;
  sigmaMode: 'auto' | 'manual';
  sigma: string;
  order: 0 | 1;
  ridge: string;
}

export const DEFAULT_FORM: ProjectionForm = {
  layout: 'grid',
  particles: '',
  spacing: '',
  spacingUnit: 'voxels',
  sigmaMode: 'auto',
  sigma: '',
  order: 0,
  ridge: '1e-8',
};

/** The server's limit on `particles`. */
export const MAX_PARTICLES = 200_000;

export type QueryResult =
  | { readonly ok: true; readonly query: URLSearchParams }
  | { readonly ok: false; readonly field: keyof ProjectionForm; readonly message: string };

const blank = (text: string) => text.trim() === '';

/**
 * The query of a form, or the first bad field. `voxelSize` (the mean cell size of the imported
 * grid, world units) converts a spacing given in voxels.
 */
export function projectionQuery(form: ProjectionForm, voxelSize: number): QueryResult {
  const query = new URLSearchParams({ layout: form.layout, order: String(form.order) });
  if (!blank(form.particles)) {
    const n = Number(form.particles);
    if (!Number.isInteger(n) || n < 1 || n > MAX_PARTICLES) {
      return {
        ok: false,
        field: 'particles',
        message:
          `Particles must be a whole number from 1 to ` +
          `${MAX_PARTICLES.toLocaleString('en-US')}, got "${form.particles}"`,
      };
    }
    query.set('particles', String(n));
  }
  if (!blank(form.spacing)) {
    const h = Number(form.spacing);
    if (!(Number.isFinite(h) && h > 0))
      return {
        ok: false,
        field: 'spacing',
        message: `Spacing must be a number > 0, got "${form.spacing}"`,
      };
    query.set('spacing', String(form.spacingUnit === 'voxels' ? h * voxelSize : h));
  }
  if (form.sigmaMode === 'manual') {
    const sigma = Number(form.sigma);
    if (blank(form.sigma) || !(Number.isFinite(sigma) && sigma > 0)) {
      return {
        ok: false,
        field: 'sigma',
        message: `Sigma must be a number > 0 (or choose auto), got "${form.sigma}"`,
      };
    }
    query.set('sigma', String(sigma));
  }
  if (!blank(form.ridge)) {
    const ridge = Number(form.ridge);
    if (!(Number.isFinite(ridge) && ridge >= 0))
      return {
        ok: false,
        field: 'ridge',
        message: `Ridge must be a number >= 0, got "${form.ridge}"`,
      };
    query.set('ridge', String(ridge));
  }
  return { ok: true, query };
}

/** Mean cell size of a grid (world units per voxel). */
export function voxelSize(spacing: readonly number[]): number {
  return spacing.reduce((a, b) => a + b, 0) / Math.max(1, spacing.length);
}

const count = (n: number) => `${n.toLocaleString('en-US')} particle${n === 1 ? '' : 's'}`;

/**
 * What the form will ask for, in words ("grid layout, about 256 particles (1 per 4² voxels),
 * automatic sigma").
 */
export function describeDefaults(form: ProjectionForm, resolution: readonly number[]): string {
  const voxels = resolution.reduce((a, b) => a * b, 1);
  const d = resolution.length;
  const size = !blank(form.spacing)
    ? `spacing ${form.spacing} ${form.spacingUnit === 'voxels' ? 'voxels' : '(world units)'}`
    : !blank(form.particles)
      ? count(Number(form.particles))
      : `about ${count(Math.max(1, Math.floor(voxels / 4 ** d)))} (1 per 4${d === 2 ? '²' : '³'} ` +
        `voxels)`;
  const sigma = form.sigmaMode === 'auto' ? 'automatic sigma (sweep)' : `sigma ${form.sigma}`;
  return `${form.layout} layout, ${size}, ${sigma}, order ${form.order}`;
}
