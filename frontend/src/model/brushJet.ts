/**
 * The matrix momentum mu of a brushed 1-jet (thesis 4.1-4.3). Users choose a gradient template
 * (conventions.md: templates are velocity gradients, never values of mu) and a strength; the
 * target gradient is strength * template, placed on the stroke's frame R = [T N] (T the unit
 * stroke direction, N it turned +90 degrees; in 3D B = the drawing plane's normal z) as
 * R G R^T. Then mu is solved, as backend/jetsolve/solve/momenta.py does for a constrained 1-jet:
 * in the trace-free basis E_e, the rows <E_e, grad u(q)> of the particle's own field (the browser's
 * evaluation, model/jetField.ts) against the target's coordinates. A lone 1-jet's gradient at its
 * centre is not -mu (2D: 2 s (3 mu - mu^T)), which is why mu is solved rather than copied.
 * The designed field's own gradient is not subtracted: the particle travels across it, so the
 * template is what the brushed particle adds wherever it is.
 */
import { TEMPLATES } from './gradients';
import { JetField } from './jetField';
import type { Mat } from './particles';

/** The brush's templates: 2D names, mapped onto the 3D drawing plane (T, N, B = z). */
export const BRUSH_TEMPLATES = ['spin-ccw', 'spin-cw', 'stretch', 'shear'] as const;
export type BrushTemplate = (typeof BRUSH_TEMPLATES)[number];

export const BRUSH_TEMPLATE_LABELS: Readonly<Record<BrushTemplate, string>> = {
  'spin-ccw': 'spin CCW',
  'spin-cw': 'spin CW',
  stretch: 'stretch',
  shear: 'shear',
};

/** The brushed particle: a 0-jet, or a 1-jet with a template gradient of some strength. */
export type BrushParticle =
  | { readonly kind: '0-jet' }
  | { readonly kind: '1-jet'; readonly template: BrushTemplate; readonly strength: number };

/** The template in local axes (T, N[, B]): spin about B, stretch along T, shear u_T = N. */
function localTemplate(template: BrushTemplate, dim: 2 | 3): Mat {
  const [name, sign] =
    dim === 2
      ? ({ 'spin-ccw': ['spin', 1], 'spin-cw': ['spin', -1], stretch: ['stretch', 1],
          shear: ['shear', 1] } as const)[template]
      : ({ 'spin-ccw': ['Rz', 1], 'spin-cw': ['Rz', -1], stretch: ['Sxy', 1],
          shear: ['Sh1', 1] } as const)[template];  // prettier-ignore
  return TEMPLATES[name].map((row) => row.map((x) => sign * x));
}

/**
 * The stroke's frame R (columns T, N[, B]) for a direction in the drawing plane; a direction
 * of no length gives the world axes.
 */
export function strokeFrame(direction: readonly number[], dim: 2 | 3): Mat {
  const len = Math.hypot(direction[0], direction[1]);
  const [tx, ty] = len > 0 ? [direction[0] / len, direction[1] / len] : [1, 0];
  if (dim === 2)
    return [
      [tx, -ty],
      [ty, tx],
    ];
  return [
    [tx, -ty, 0],
    [ty, tx, 0],
    [0, 0, 1],
  ];
}

const mulT = (r: Mat, g: Mat): Mat =>
  r.map((_, i) => r.map((__, l) => {
    let sum = 0;
    for (let j = 0; j < r.length; j++)
      for (let k = 0; k < r.length; k++) sum += r[i][j] * g[j][k] * r[l][k];
    return sum;
  }));  // prettier-ignore

/** R G R^T: a matrix given in the frame R's axes, in world axes. */
export function inFrame(frame: Mat, local: Mat): Mat {
  return mulT(frame, local);
}

/** strength * template, placed on the stroke's frame for `direction` (world axes). */
export function templateGradient(
  template: BrushTemplate,
  strength: number,
  dim: 2 | 3,
  direction: readonly number[],
): Mat {
  if (!Number.isFinite(strength))
    throw new RangeError(`strength must be a finite number, got ${strength}`);
  const local = localTemplate(template, dim).map((row) => row.map((x) => strength * x));
  return inFrame(strokeFrame(direction, dim), local);
}

/** An orthonormal basis (Frobenius) of the trace-free d x d matrices, as kernel/basis.py. */
export function traceFreeBasis(dim: 2 | 3): Mat[] {
  const unit = (entries: [number, number, number][]) => {
    const m: Mat = Array.from({ length: dim }, () => new Array<number>(dim).fill(0));
    for (const [i, l, x] of entries) m[i][l] = x;
    return m;
  };
  const r2 = Math.SQRT1_2;
  const basis: Mat[] = [];
  for (let i = 0; i < dim; i++)
    for (let l = i + 1; l < dim; l++) {
      basis.push(unit([[i, l, r2], [l, i, r2]]));
      basis.push(unit([[i, l, r2], [l, i, -r2]]));
    }
  basis.push(unit([[0, 0, r2], [1, 1, -r2]]));
  if (dim === 3) {
    const r6 = 1 / Math.sqrt(6);
    basis.push(unit([[0, 0, r6], [1, 1, r6], [2, 2, -2 * r6]]));
  }
  return basis;
}

const dot = (a: Mat, b: ArrayLike<number>, d: number) => {
  let sum = 0;
  for (let i = 0; i < d; i++) for (let l = 0; l < d; l++) sum += a[i][l] * b[i * d + l];
  return sum;
};

/** Solve the small dense system m x = g (Gaussian elimination with partial pivoting). */
function solveDense(m: number[][], g: number[]): number[] {
  const n = g.length;
  const a = m.map((row, i) => [...row, g[i]]);
  for (let c = 0; c < n; c++) {
    let pivot = c;
    for (let r = c + 1; r < n; r++) if (Math.abs(a[r][c]) > Math.abs(a[pivot][c])) pivot = r;
    if (!(Math.abs(a[pivot][c]) > 1e-300)) throw new RangeError('the 1-jet solve is singular');
    [a[c], a[pivot]] = [a[pivot], a[c]];
    for (let r = c + 1; r < n; r++) {
      const f = a[r][c] / a[c][c];
      for (let k = c; k <= n; k++) a[r][k] -= f * a[c][k];
    }
  }
  const x = new Array<number>(n).fill(0);
  for (let r = n - 1; r >= 0; r--) {
    let sum = a[r][n];
    for (let k = r + 1; k < n; k++) sum -= a[r][k] * x[k];
    x[r] = sum / a[r][r];
  }
  return x;
}

/**
 * The trace-free mu whose lone 1-jet (size sigma, kernel blend a) has the velocity gradient
 * `gradient` at its centre (its trace, which no divergence-free field has, is left out).
 */
export function loneJetMu(gradient: Mat, sigma: number, dim: 2 | 3, a: number): Mat {
  if (!(sigma > 0)) throw new RangeError(`sigma must be > 0, got ${sigma}`);
  const basis = traceFreeBasis(dim);
  const origin = new Array<number>(dim).fill(0);
  const gradientOf = (mu: Mat) =>
    new JetField([{ position: origin, momentum: origin, mu, sigma }], { dim, a, tol: 0 })
      .sample(origin).gradient;  // prettier-ignore
  const columns = basis.map(gradientOf);
  const m = basis.map((e) => columns.map((column) => dot(e, column, dim)));
  const flat = gradient.flat();
  const c = solveDense(m, basis.map((e) => dot(e, flat, dim)));
  return origin.map((_, i) =>
    origin.map((__, l) => basis.reduce((sum, e, f) => sum + c[f] * e[i][l], 0)),
  );
}

/**
 * The brushed particle's mu as a function of the stroke's direction (null: a 0-jet). mu is
 * solved once in the local axes and turned with the frame: the kernel is isotropic, so
 * mu(R G R^T) = R mu(G) R^T.
 */
export function brushMu(
  particle: BrushParticle,
  sigma: number,
  scenery: { readonly dim: 2 | 3; readonly a: number },
): ((direction: readonly number[]) => Mat) | null {
  if (particle.kind === '0-jet') return null;
  const { dim, a } = scenery;
  const local = templateGradient(particle.template, particle.strength, dim, [1, 0]);
  const mu = loneJetMu(local, sigma, dim, a);
  return (direction) => inFrame(strokeFrame(direction, dim), mu);
}
