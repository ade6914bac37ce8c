/**
 * The projection options form as plain data, and its query for `POST /api/projections`: checked
 * here first so that a bad value is named next to the form instead of coming back as a 422.
 */

export type Layout = 'grid' | 'poisson' | 'adaptive';
export type SpacingUnit = 'world' | 'voxels';
/** "off": the particle count and spacing fields decide; else the .jetz file's ratio. */
export type RatioMode = 'off' | '10' | '30' | 'custom';
export type Precision = 'float32' | 'float16';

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
  ratioMode: RatioMode;
  /** The custom ratio (R in R : 1). */
  ratio: string;
  precision: Precision;
}

export const DEFAULT_FORM: ProjectionForm = {
  ratioMode: 'off',
  ratio: '',
  precision: 'float32',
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

/** The ratio R of a form (R : 1), null when the form sets no ratio, NaN when it is not valid. */
export function formRatio(form: ProjectionForm): number | null {
  if (form.ratioMode === 'off') return null;
  const r = Number(form.ratioMode === 'custom' ? form.ratio : form.ratioMode);
  return form.ratioMode === 'custom' && blank(form.ratio) ? Number.NaN : r;
}

/**
 * Whether the server picks the order: a ratio fit with an automatic sigma sweeps both orders
 * and keeps the one with the smaller held-out error (with a given sigma it has no held-out
 * error to compare, so the form's order is sent).
 */
export function serverChoosesOrder(form: ProjectionForm): boolean {
  return formRatio(form) !== null && form.sigmaMode === 'auto';
}

/**
 * The query of a form, or the first bad field. `voxelSize` (the mean cell size of the imported
 * grid, world units) converts a spacing given in voxels. A ratio leaves the particle count,
 * spacing and order to the server, which fits them to the bytes.
 */
export function projectionQuery(form: ProjectionForm, voxelSize: number): QueryResult {
  const query = new URLSearchParams({ layout: form.layout });
  const ratio = formRatio(form);
  if (ratio !== null) {
    if (!(Number.isFinite(ratio) && ratio > 1)) {
      return {
        ok: false,
        field: 'ratio',
        message: `The ratio must be a number > 1 (R in R : 1), got "${form.ratio}"`,
      };
    }
    if (form.layout !== 'grid') {
      return {
        ok: false,
        field: 'layout',
        message: 'A ratio fit uses the grid layout (its positions cost no bytes)',
      };
    }
    // the server chooses the lattice for the bytes, and sigma and order unless given
    query.set('ratio', String(ratio));
    query.set('precision', form.precision);
  } else if (!blank(form.particles)) {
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
  if (!serverChoosesOrder(form)) query.set('order', String(form.order));
  if (ratio === null && !blank(form.spacing)) {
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
  const ratio = formRatio(form);
  if (ratio !== null && Number.isFinite(ratio) && ratio > 1) {
    const raw = voxels * d * 4;
    const sigma = form.sigmaMode === 'auto' ? 'automatic sigma (sweep)' : `sigma ${form.sigma}`;
    const order = serverChoosesOrder(form)
      ? 'the order with the least held-out error'
      : `order ${form.order}`;
    return (
      `grid layout, a .jetz file of about ${Math.round(raw / ratio).toLocaleString('en-US')} ` +
      `bytes (${ratio} : 1 of the ${raw.toLocaleString('en-US')} bytes of raw float32 samples, ` +
      `${form.precision}), ${sigma}, ${order}`
    );
  }
  const size = !blank(form.spacing)
    ? `spacing ${form.spacing} ${form.spacingUnit === 'voxels' ? 'voxels' : '(world units)'}`
    : !blank(form.particles)
      ? count(Number(form.particles))
      : `about ${count(Math.max(1, Math.floor(voxels / 4 ** d)))} (1 per 4${d === 2 ? '²' : '³'} ` +
        `voxels)`;
  const sigma = form.sigmaMode === 'auto' ? 'automatic sigma (sweep)' : `sigma ${form.sigma}`;
  return `${form.layout} layout, ${size}, ${sigma}, order ${form.order}`;
}
