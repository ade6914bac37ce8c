/**
 * The generator form as plain data (what the panel binds to) and the scene element it makes.
 * Pure: no DOM, no three.js. `elementFromForm` is the only place that knows the element shapes.
 */
import type { Element, GradientTemplateTerm } from '../model/generated/scene';
import { TEMPLATE_NAMES_2D, TEMPLATE_NAMES_3D } from '../model/gradients';

export type GeneratorType = Element['type'];
export const GENERATOR_TYPES: readonly GeneratorType[] = [
  'curve',
  'circle',
  'helix',
  'grid',
  'poisson',
];

type Name2D = (typeof TEMPLATE_NAMES_2D)[number];
type Name3D = (typeof TEMPLATE_NAMES_3D)[number];

export interface GeneratorForm {
  type: GeneratorType;
  order: 0 | 1;
  sampling: 'count' | 'spacing';
  count: number;
  spacing: number;
  /** The spacing follows sigma (defaultSpacing) until the user sets it. */
  spacingFollowsSigma: boolean;
  /** sigma at the start; also the constant sigma when `sigmaProfile` is false. */
  sigmaStart: number;
  sigmaEnd: number;
  sigmaProfile: boolean;
  speed: number;
  frame: 'frenet' | 'bishop';
  gradientMode: 'relative' | 'absolute';
  /** Template weights (2D names in 2D scenes, Table 4.1 names in 3D). */
  weights: Record<Name2D | Name3D, number>;
  closed: boolean;
  spline: 'polyline' | 'catmull-rom' | 'bspline';
  center: { x: number; y: number; z: number };
  radius: number;
  /** Circle normal (3D) / helix axis. */
  axis: { x: number; y: number; z: number };
  pitch: number;
  turns: number;
  /** Velocity of grid and Poisson particles. */
  velocity: { x: number; y: number; z: number };
  seed: number;
}

/** Default form values for a `dim` scene (a unit circle, a rising helix, etc.). */
export function defaultForm(dim: 2 | 3): GeneratorForm {
  const weights = Object.fromEntries(
    [...TEMPLATE_NAMES_2D, ...TEMPLATE_NAMES_3D].map((n) => [n, 0]),
  ) as GeneratorForm['weights'];
  return {
    type: dim === 2 ? 'curve' : 'helix',
    order: 0,
    sampling: 'spacing',
    count: 8,
    spacing: SPACING_PER_SIGMA * 0.5,
    spacingFollowsSigma: true,
    sigmaStart: 0.5,
    sigmaEnd: 0.5,
    sigmaProfile: false,
    speed: 1,
    frame: 'frenet',
    gradientMode: 'relative',
    weights,
    closed: false,
    spline: 'catmull-rom',
    center: { x: 0, y: 0, z: 0 },
    radius: 1,
    axis: dim === 2 ? { x: 0, y: 0, z: 1 } : { x: 0, y: 1, z: 0 },
    pitch: 1,
    turns: 2,
    velocity: { x: 1, y: 0, z: 0 },
    seed: 0,
  };
}

/**
 * Particles along a curve, circle or helix are placed this many sigma apart by default: close
 * enough that the flow along the curve is one clean ribbon (a test solves the default curve
 * field and checks it), and above the 0.75 sigma below which 1-jet solves are ill-conditioned.
 */
export const SPACING_PER_SIGMA = 0.8;
/** Past this many sigma between neighbours the flow breaks into eddies between particles. */
export const GAP_WARN_SIGMA = 1.2;

/** The default spacing for the form's sigma (its mean when sigma goes from start to end). */
export function defaultSpacing(
  form: Pick<GeneratorForm, 'sigmaStart' | 'sigmaEnd' | 'sigmaProfile'>,
): number {
  const sigma = form.sigmaProfile ? (form.sigmaStart + form.sigmaEnd) / 2 : form.sigmaStart;
  return Number((SPACING_PER_SIGMA * sigma).toPrecision(12));
}

/** Length of a polyline through `points` (closed: back to the first). */
function polylineLength(points: readonly (readonly number[])[], closed: boolean): number {
  let length = 0;
  const n = points.length;
  for (let i = 1; i < n + (closed ? 1 : 0); i++) {
    const a = points[i - 1];
    const b = points[i % n];
    length += Math.hypot(...a.map((x, k) => b[k] - x));
  }
  return length;
}

/**
 * The distance between neighbouring particles the form gives along its curve (the spacing, or
 * the length over the count), or null when it places no particles along a curve. A drawn curve's
 * length is its control polygon's (the spline is about as long).
 */
export function alongSpacing(
  form: GeneratorForm,
  dim: 2 | 3,
  controlPoints: readonly (readonly number[])[] = [],
): number | null {
  if (form.sampling === 'spacing') {
    return isAlong(form.type) ? form.spacing : null;
  }
  let length: number;
  let closed = true;
  if (form.type === 'circle') length = 2 * Math.PI * form.radius;
  else if (form.type === 'helix' && dim === 3)
    length = form.turns * Math.hypot(2 * Math.PI * form.radius, form.pitch);
  else if (form.type === 'curve' && controlPoints.length >= 2) {
    closed = form.closed;
    length = polylineLength(controlPoints, closed);
  } else return null;
  const count = Math.max(1, Math.round(form.count));
  const gaps = closed ? count : count - 1;
  return gaps > 0 ? length / gaps : null;
}

/**
 * The gap warning: particles further apart than GAP_WARN_SIGMA times their sigma (the smaller
 * end's when sigma varies) leave room for eddies between them; null when they are close enough.
 */
export function gapWarning(
  form: GeneratorForm,
  dim: 2 | 3,
  controlPoints: readonly (readonly number[])[] = [],
): string | null {
  const spacing = alongSpacing(form, dim, controlPoints);
  if (spacing === null) return null;
  const sigma = form.sigmaProfile ? Math.min(form.sigmaStart, form.sigmaEnd) : form.sigmaStart;
  if (!(sigma > 0)) return null;
  const ratio = spacing / sigma;
  if (ratio <= GAP_WARN_SIGMA) return null;
  return (
    `particles ${formatSigmas(spacing)} apart are ${formatSigmas(ratio)} sigma: the flow breaks ` +
    `into eddies between particles (keep the spacing at most ${GAP_WARN_SIGMA} sigma, e.g. ` +
    `${formatSigmas(SPACING_PER_SIGMA * sigma)})`
  );
}

const isAlong = (type: GeneratorType) =>
  type === 'curve' || type === 'circle' || type === 'helix';

const formatSigmas = (x: number) => String(Number(x.toPrecision(3)));

const vec = (v: { x: number; y: number; z: number }, dim: 2 | 3): number[] =>
  dim === 2 ? [v.x, v.y] : [v.x, v.y, v.z];

function terms(form: GeneratorForm, dim: 2 | 3): GradientTemplateTerm[] {
  const names: readonly (Name2D | Name3D)[] = dim === 2 ? TEMPLATE_NAMES_2D : TEMPLATE_NAMES_3D;
  return names
    .filter((n) => form.weights[n] !== 0)
    .map((name) => ({ name, weight: form.weights[name] }));
}

export interface FormGeometry {
  /** Control points of a curve (drawn by the user). */
  controlPoints?: readonly (readonly number[])[];
  /** Box of grid and Poisson fills (the scene bounds by default). */
  box?: { min: readonly number[]; max: readonly number[] };
}

/**
 * The scene element described by `form` in a `dim` scene, with id `id`.
 * Throws RangeError when a curve has fewer than two control points or a box is missing.
 */
export function elementFromForm(
  form: GeneratorForm,
  dim: 2 | 3,
  id: string,
  geometry: FormGeometry = {},
): Element {
  const sigma = form.sigmaProfile
    ? { start: form.sigmaStart, end: form.sigmaEnd }
    : form.sigmaStart;
  const sampling =
    form.sampling === 'count'
      ? { count: Math.max(1, Math.round(form.count)) }
      : { spacing: form.spacing };
  const common = { id, order: form.order };
  const gradient =
    form.order === 1 ? { gradient: { mode: form.gradientMode, terms: terms(form, dim) } } : {};
  const along = { ...common, sampling, sigma, speed: form.speed, frame: form.frame, ...gradient };
  switch (form.type) {
    case 'curve': {
      const points = geometry.controlPoints ?? [];
      if (points.length < 2)
        throw new RangeError(`a curve needs at least 2 control points, got ${points.length}`);
      return {
        ...along,
        type: 'curve',
        controlPoints: points.map((p) => [...p]) as never,
        spline: form.spline,
        closed: form.closed,
      };
    }
    case 'circle':
      return {
        ...along,
        type: 'circle',
        center: vec(form.center, dim) as never,
        radius: form.radius,
        ...(dim === 3 ? { normal: vec(form.axis, 3) as never } : {}),
      };
    case 'helix':
      if (dim !== 3) throw new RangeError('a helix needs a 3D scene');
      return {
        ...along,
        type: 'helix',
        center: vec(form.center, 3) as never,
        axis: vec(form.axis, 3) as never,
        radius: form.radius,
        pitch: form.pitch,
        turns: form.turns,
      };
    case 'grid':
    case 'poisson': {
      const box = geometry.box;
      if (!box) throw new RangeError(`a ${form.type} fill needs a box`);
      const fill = {
        ...common,
        sigma: form.sigmaStart,
        min: [...box.min] as never,
        max: [...box.max] as never,
        velocity: vec(form.velocity, dim) as never,
        ...gradient,
      };
      return form.type === 'grid'
        ? { ...fill, type: 'grid', sampling: { spacing: form.spacing } }
        : { ...fill, type: 'poisson', radius: form.spacing, seed: Math.round(form.seed) };
    }
    default:
      throw new RangeError(`unknown generator type ${JSON.stringify(form.type)}`);
  }
}

const xyz = (p: readonly number[] | undefined, fallback: { x: number; y: number; z: number }) =>
  p ? { x: p[0], y: p[1], z: p[2] ?? 0 } : { ...fallback };

/** The form showing `element` (inverse of elementFromForm for the fields the form has). */
export function formFromElement(element: Element, dim: 2 | 3): GeneratorForm {
  const form = defaultForm(dim);
  form.type = element.type;
  form.order = element.order ?? 0;
  const sampling =
    'sampling' in element
      ? (element.sampling as { count?: number; spacing?: number } | undefined)
      : undefined;
  // an element's sampling is its own: it never follows sigma
  form.spacingFollowsSigma = false;
  if (sampling?.count !== undefined) {
    form.sampling = 'count';
    form.count = sampling.count;
  } else if (sampling?.spacing !== undefined) {
    form.sampling = 'spacing';
    form.spacing = sampling.spacing;
  }
  const sigma = element.sigma;
  if (typeof sigma === 'number') {
    form.sigmaStart = sigma;
    form.sigmaEnd = sigma;
  } else {
    form.sigmaProfile = true;
    form.sigmaStart = sigma.start ?? sigma.values?.[0] ?? 0.5;
    form.sigmaEnd = sigma.end ?? sigma.values?.[sigma.values.length - 1] ?? form.sigmaStart;
  }
  if (sampling === undefined && isAlong(element.type)) {
    // no sampling: the element places its particles sigma apart (the scene format's default)
    form.spacing = form.sigmaProfile ? (form.sigmaStart + form.sigmaEnd) / 2 : form.sigmaStart;
  }
  if ('speed' in element && typeof element.speed === 'number') form.speed = element.speed;
  if ('frame' in element && element.frame) form.frame = element.frame;
  if (element.gradient?.mode) form.gradientMode = element.gradient.mode;
  for (const t of element.gradient?.terms ?? [])
    form.weights[t.name as Name2D | Name3D] += t.weight;
  switch (element.type) {
    case 'curve':
      form.closed = element.closed ?? false;
      form.spline = element.spline ?? 'catmull-rom';
      break;
    case 'circle':
      form.center = xyz(element.center, form.center);
      form.radius = element.radius;
      if (element.normal) form.axis = xyz(element.normal, form.axis);
      break;
    case 'helix':
      form.center = xyz(element.center, form.center);
      form.radius = element.radius;
      if (element.axis) form.axis = xyz(element.axis, form.axis);
      form.pitch = element.pitch;
      form.turns = element.turns;
      break;
    case 'grid':
      form.spacing = element.sampling?.spacing ?? form.spacing;
      if (element.velocity) form.velocity = xyz(element.velocity, form.velocity);
      break;
    case 'poisson':
      form.spacing = element.radius;
      form.seed = element.seed ?? 0;
      if (element.velocity) form.velocity = xyz(element.velocity, form.velocity);
      break;
  }
  return form;
}

/** Top-level keys whose values differ between two elements (what an edit must set). */
export function changedKeys(before: Element, after: Element): string[] {
  const keys = new Set([...Object.keys(before), ...Object.keys(after)]);
  const a = before as unknown as Record<string, unknown>;
  const b = after as unknown as Record<string, unknown>;
  return [...keys].filter((k) => JSON.stringify(a[k]) !== JSON.stringify(b[k]));
}
