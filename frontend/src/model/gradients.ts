/**
 * Gradient entry helpers. Matrices are velocity gradients G[i][l] = du_i/dx_l (conventions.md).
 *
 * 2D controls (independent, and invertible on trace-free matrices):
 * - spin rate w: the vorticity, du_y/dx - du_x/dy = w (the fluid turns counter-clockwise at
 *   angular velocity w/2 for w > 0); contributes (w/2) [[0,-1],[1,0]];
 * - stretch s: du_x/dx = s, du_y/dy = -s (stretch along x, squeeze along y);
 * - shear h: pure (symmetric) shear, du_x/dy = du_y/dx = h.
 * So G = [[s, h - w/2], [h + w/2, -s]].
 *
 * 3D: the thesis's Table 4.1 templates, named as in the schema (Sxy, Sxz, Syz, Rx, Ry, Rz, Sh1,
 * Sh2, Sh3), G = sum weight * template. The 2D schema templates (spin, stretch, shear) are also
 * here, to read a gradient template {terms, matrix} as a matrix.
 *
 * A target gradient with a trace cannot be met by a divergence-free field: `removeTrace`
 * subtracts trace/d * I and says how much it removed, for the UI to show.
 */
import type { GradientTemplateTerm, TemplateName } from './generated/scene';
import { checkMatrix, zeroMatrix, type Mat } from './particles';

export const TEMPLATE_NAMES_2D = ['spin', 'stretch', 'shear'] as const;
export const TEMPLATE_NAMES_3D = [
  'Sxy',
  'Sxz',
  'Syz',
  'Rx',
  'Ry',
  'Rz',
  'Sh1',
  'Sh2',
  'Sh3',
] as const;

/** The template matrices of shared/schema (gradientTerm description). */
export const TEMPLATES: Readonly<Record<TemplateName, readonly (readonly number[])[]>> = {
  spin: [
    [0, -1],
    [1, 0],
  ],
  stretch: [
    [1, 0],
    [0, -1],
  ],
  shear: [
    [0, 1],
    [0, 0],
  ],
  Sxy: [
    [1, 0, 0],
    [0, -1, 0],
    [0, 0, 0],
  ],
  Sxz: [
    [1, 0, 0],
    [0, 0, 0],
    [0, 0, -1],
  ],
  Syz: [
    [0, 0, 0],
    [0, 1, 0],
    [0, 0, -1],
  ],
  Rx: [
    [0, 0, 0],
    [0, 0, -1],
    [0, 1, 0],
  ],
  Ry: [
    [0, 0, -1],
    [0, 0, 0],
    [1, 0, 0],
  ],
  Rz: [
    [0, -1, 0],
    [1, 0, 0],
    [0, 0, 0],
  ],
  Sh1: [
    [0, 1, 0],
    [0, 0, 0],
    [0, 0, 0],
  ],
  Sh2: [
    [0, 0, 0],
    [0, 0, 1],
    [0, 0, 0],
  ],
  Sh3: [
    [0, 0, 1],
    [0, 0, 0],
    [0, 0, 0],
  ],
};

/** What a 3D table row shows: name, a short label and the template matrix. */
export interface TemplateRow {
  readonly name: TemplateName;
  readonly label: string;
  readonly matrix: readonly (readonly number[])[];
}

/** Table 4.1 rows in the schema's order, for a scale / rotation / shear table with weights. */
export const TABLE_3D: readonly TemplateRow[] = [
  { name: 'Sxy', label: 'scale x / y' },
  { name: 'Sxz', label: 'scale x / z' },
  { name: 'Syz', label: 'scale y / z' },
  { name: 'Rx', label: 'rotate about x' },
  { name: 'Ry', label: 'rotate about y' },
  { name: 'Rz', label: 'rotate about z' },
  { name: 'Sh1', label: 'shear x by y' },
  { name: 'Sh2', label: 'shear y by z' },
  { name: 'Sh3', label: 'shear x by z' },
].map((row) => ({
  ...row,
  name: row.name as TemplateName,
  matrix: TEMPLATES[row.name as TemplateName],
}));

export function templateNames(dim: 2 | 3): readonly TemplateName[] {
  return dim === 2 ? TEMPLATE_NAMES_2D : TEMPLATE_NAMES_3D;
}

export interface Controls2D {
  /** Vorticity du_y/dx - du_x/dy. */
  readonly spin: number;
  /** du_x/dx (and -du_y/dy). */
  readonly stretch: number;
  /** Pure shear du_x/dy = du_y/dx. */
  readonly shear: number;
}

export interface Controls2DReading extends Controls2D {
  /** The trace the controls cannot express (removed; 0 for a trace-free matrix). */
  readonly trace: number;
}

function finite(name: string, x: number): number {
  if (!Number.isFinite(x)) throw new RangeError(`${name} must be a finite number, got ${x}`);
  return x;
}

/** The 2D gradient of spin rate, stretch and shear (see the module comment). */
export function matrixFromControls2D(controls: Controls2D): Mat {
  const w = finite('spin', controls.spin);
  const s = finite('stretch', controls.stretch);
  const h = finite('shear', controls.shear);
  return [
    [s, h - w / 2],
    [h + w / 2, -s],
  ];
}

/**
 * The controls of a 2D gradient, and the trace they leave out. Inverse of matrixFromControls2D on
 * trace-free matrices.
 */
export function controlsFromMatrix2D(matrix: readonly (readonly number[])[]): Controls2DReading {
  const [[a, b], [c, d]] = checkMatrix('matrix', matrix, 2);
  return { spin: c - b, stretch: (a - d) / 2, shear: (b + c) / 2, trace: a + d };
}

/**
 * The same controls as schema template terms (spin, stretch, shear), so sum(weight * template) =
 * matrixFromControls2D.
 */
export function termsFromControls2D(controls: Controls2D): GradientTemplateTerm[] {
  // pure shear h = h (2 shear + spin); spin rate w = (w / 2) spin
  return [
    { name: 'spin', weight: finite('spin', controls.spin) / 2 + finite('shear', controls.shear) },
    { name: 'stretch', weight: finite('stretch', controls.stretch) },
    { name: 'shear', weight: 2 * controls.shear },
  ];
}

/**
 * sum(weight * template) (+ matrix), for a gradient template of a `dim` scene; refuses names of the
 * other dimension.
 */
export function matrixFromTerms(
  dim: 2 | 3,
  terms: readonly GradientTemplateTerm[],
  matrix?: readonly (readonly number[])[],
): Mat {
  if (dim !== 2 && dim !== 3) throw new RangeError(`dim must be 2 or 3, got ${dim}`);
  const out = matrix === undefined ? zeroMatrix(dim) : checkMatrix('matrix', matrix, dim);
  const allowed = templateNames(dim);
  for (const [k, term] of terms.entries()) {
    if (!allowed.includes(term.name))
      throw new RangeError(
        `terms[${k}].name ${JSON.stringify(term.name)} is not a ${dim}D template ` +
          `(${allowed.join(', ')})`,
      );
    const w = finite(`terms[${k}].weight`, term.weight);
    TEMPLATES[term.name].forEach((row, i) => row.forEach((x, l) => (out[i][l] += w * x)));
  }
  return out;
}

/** The weights of the 3D table as terms (zero weights left out). */
export function termsFromTable3D(
  weights: Partial<Record<(typeof TEMPLATE_NAMES_3D)[number], number>>,
): GradientTemplateTerm[] {
  return TEMPLATE_NAMES_3D.filter((name) => (weights[name] ?? 0) !== 0).map((name) => ({
    name,
    weight: finite(name, weights[name] as number),
  }));
}

export interface TraceRemoval {
  /** The trace-free matrix: input - (trace / d) I. */
  readonly matrix: Mat;
  /** The input's trace (= its divergence, as a gradient). */
  readonly trace: number;
  /** The amount subtracted from each diagonal entry, trace / d. */
  readonly removed: number;
}

/** Remove the trace of a d x d matrix (d = 2, 3), reporting what was removed. */
export function removeTrace(matrix: readonly (readonly number[])[]): TraceRemoval {
  const d = Array.isArray(matrix) ? matrix.length : 0;
  if (d !== 2 && d !== 3)
    throw new RangeError(`matrix must be 2x2 or 3x3, got ${JSON.stringify(matrix)}`);
  const m = checkMatrix('matrix', matrix, d);
  const trace = m.reduce((sum, row, i) => sum + row[i], 0);
  const removed = trace / d;
  return {
    matrix: m.map((row, i) => row.map((x, l) => (i === l ? x - removed : x))),
    trace,
    removed,
  };
}

/** The sentence the UI shows after a trace removal ('' when there was nothing to remove). */
export function describeTraceRemoval(removal: TraceRemoval, tolerance = 1e-12): string {
  if (Math.abs(removal.trace) <= tolerance) return '';
  const fmt = (x: number) => Number(x.toPrecision(4)).toString();
  return `trace ${fmt(removal.trace)} removed (${fmt(removal.removed)} from each diagonal ` +
      `entry): ` +
      `a divergence-free field has a trace-free gradient`;
}
