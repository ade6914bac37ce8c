/**
 * The semantic checks of shared/schema/README.md that JSON Schema cannot express, mirroring
 * jetsolve.scene (same paths): lengths equal to dim, d x d matrices (wrong row count at the
 * matrix, wrong row length at the row), finite numbers, min < max (at .../max/<axis>), unique
 * element and particle ids (at the second), particle-to-element references, helix and circle
 * normal only in 3D, non-zero normal and axis, template names of the scene's dimension, closed
 * curves with >= 3 control points, control points not all equal; and the timeline's
 * (jetsolve/scene/timeline.py): a keyed state's position/momentum of dim entries and mu d x d,
 * ids unique within a key (at the second), every key holding the ids of /timeline/keys/0 (a
 * missing one at the key's particles, an extra one at its id), no two keys at one time (at the
 * second).
 *
 * `semanticErrors` assumes the document passed the schema; `checkScene` runs both.
 */
import type { Element, JetfieldScene, Timeline } from './generated/scene';
import { templateNames } from './gradients';
import { type SceneError, type SceneValidation, validateScene } from './validateScene';

type Path = readonly (string | number)[];
const pointer = (path: Path) =>
  path.map((p) => `/${String(p).replace(/~/g, '~0').replace(/\//g, '~1')}`).join('');
const show = (value: unknown) => JSON.stringify(value);

function* nonFinite(value: unknown, path: Path): Generator<SceneError> {
  if (typeof value === 'number') {
    if (!Number.isFinite(value))
      yield { path: pointer(path), message: `${value} is not a finite number` };
  } else if (Array.isArray(value)) {
    for (const [i, v] of value.entries()) yield* nonFinite(v, [...path, i]);
  } else if (value !== null && typeof value === 'object') {
    for (const [k, v] of Object.entries(value)) yield* nonFinite(v, [...path, k]);
  }
}

function* vector(value: readonly unknown[], path: Path, d: number): Generator<SceneError> {
  if (value.length !== d)
    yield {
      path: pointer(path),
      message: `${show(value)} has ${value.length} numbers; a ${d}D scene needs ${d}`,
    };
}

function* matrix(
  value: readonly (readonly unknown[])[],
  path: Path,
  d: number,
): Generator<SceneError> {
  if (value.length !== d) {
    yield {
      path: pointer(path),
      message: `${value.length}-row matrix ${show(value)} in a ${d}D scene; expected ${d}x${d}`,
    };
    return;
  }
  for (const [r, row] of value.entries()) {
    if (row.length !== d)
      yield {
        path: pointer([...path, r]),
        message: `row ${show(row)} has ${row.length} numbers; a ${d}D scene needs ${d}`,
      };
  }
}

function* nonZero(value: readonly number[], path: Path): Generator<SceneError> {
  if (!value.some((v) => v !== 0))
    yield { path: pointer(path), message: `${show(value)} has zero length; a direction is needed` };
}

function* box(
  lo: readonly number[],
  hi: readonly number[],
  path: Path,
  d: number,
): Generator<SceneError> {
  yield* vector(lo, [...path, 'min'], d);
  yield* vector(hi, [...path, 'max'], d);
  if (lo.length !== d || hi.length !== d) return;
  for (let axis = 0; axis < d; axis += 1) {
    if (!(lo[axis] < hi[axis])) {
      yield {
        path: pointer([...path, 'max', axis]),
        message: `max ${hi[axis]} is not greater than min ${lo[axis]} on axis ${axis}`,
      };
    }
  }
}

function* element(e: Element, path: Path, d: 2 | 3): Generator<SceneError> {
  if (e.type === 'helix' && d !== 3) {
    yield {
      path: pointer([...path, 'type']),
      message: `"helix" needs a 3D scene; this scene has dim ${d}`,
    };
    return;
  }
  if (e.type === 'curve') {
    for (const [i, point] of e.controlPoints.entries())
      yield* vector(point, [...path, 'controlPoints', i], d);
    if ((e.closed ?? false) && e.controlPoints.length < 3) {
      yield {
        path: pointer([...path, 'controlPoints']),
        message: `a closed curve needs at least 3 control points, got ${e.controlPoints.length}`,
      };
    } else if (e.controlPoints.every((p) => show(p) === show(e.controlPoints[0]))) {
      yield {
        path: pointer([...path, 'controlPoints']),
        message: `control points ${show(e.controlPoints)} are all equal; the curve has no length`,
      };
    }
  }
  if (e.type === 'circle' || e.type === 'helix') yield* vector(e.center, [...path, 'center'], d);
  if (e.type === 'circle' && e.normal !== undefined) {
    if (d !== 3) {
      yield {
        path: pointer([...path, 'normal']),
        message: `normal ${show(e.normal)} is only allowed in a 3D scene (dim is ${d})`,
      };
    } else {
      yield* vector(e.normal, [...path, 'normal'], d);
      yield* nonZero(e.normal, [...path, 'normal']);
    }
  }
  if (e.type === 'helix' && e.axis !== undefined) {
    yield* vector(e.axis, [...path, 'axis'], d);
    yield* nonZero(e.axis, [...path, 'axis']);
  }
  if (e.type === 'grid' || e.type === 'poisson') {
    yield* box(e.min, e.max, path, d);
    if (e.velocity !== undefined) yield* vector(e.velocity, [...path, 'velocity'], d);
  }
  if (e.type === 'grid' && e.counts !== undefined) yield* vector(e.counts, [...path, 'counts'], d);
  if (e.gradient !== undefined) {
    if (e.gradient.matrix !== undefined)
      yield* matrix(e.gradient.matrix, [...path, 'gradient', 'matrix'], d);
    const allowed = templateNames(d);
    for (const [t, term] of (e.gradient.terms ?? []).entries()) {
      if (!allowed.includes(term.name)) {
        yield {
          path: pointer([...path, 'gradient', 'terms', t, 'name']),
          message: `${show(term.name)} is not a ${d}D template (use ${allowed.join(', ')})`,
        };
      }
    }
  }
}

/** Ids in messages as jetsolve shows them: JSON, cut to 60 characters. */
const showId = (value: unknown) => {
  const text = show(value);
  return text.length <= 60 ? text : `${text.slice(0, 57)}...`;
};

function* timeline(t: Timeline, d: number): Generator<SceneError> {
  const firstTime = new Map<number, number>();
  let firstIds: string[] | null = null;
  for (const [k, key] of t.keys.entries()) {
    const at = ['timeline', 'keys', k];
    const earlier = firstTime.get(key.time);
    if (earlier !== undefined)
      yield {
        path: pointer([...at, 'time']),
        message: `two keys at time ${show(key.time)} (also /timeline/keys/${earlier}/time)`,
      };
    else firstTime.set(key.time, k);
    const seen = new Map<string, number>();
    let duplicated = false;
    for (const [i, state] of key.particles.entries()) {
      const path = [...at, 'particles', i];
      yield* vector(state.position, [...path, 'position'], d);
      yield* vector(state.momentum, [...path, 'momentum'], d);
      if (state.mu !== undefined) yield* matrix(state.mu, [...path, 'mu'], d);
      const other = seen.get(state.id);
      if (other !== undefined) {
        yield {
          path: pointer([...path, 'id']),
          message:
            `duplicate particle id ${showId(state.id)} in this key (also at ` +
            `/timeline/keys/${k}/particles/${other}/id)`,
        };
        duplicated = true;
      } else seen.set(state.id, i);
    }
    if (duplicated) continue; // that error says it; the id sets are compared once ids are unique
    if (firstIds === null) {
      firstIds = [...seen.keys()];
      continue;
    }
    const missing = firstIds.find((id) => !seen.has(id));
    if (missing !== undefined)
      yield {
        path: pointer([...at, 'particles']),
        message:
          `the key has no state for particle ${showId(missing)}, which /timeline/keys/0 has: ` +
          'every key holds the same particle ids',
      };
    const first = new Set(firstIds);
    const extra = [...seen.keys()].find((id) => !first.has(id));
    if (extra !== undefined)
      yield {
        path: pointer([...at, 'particles', seen.get(extra) ?? 0, 'id']),
        message:
          `particle ${showId(extra)} is not in /timeline/keys/0: every key holds the same ` +
          'particle ids',
      };
  }
}

/** The semantic errors of a schema-valid scene, in document order (bounds, elements, particles,
 * timeline). */
export function semanticErrors(scene: JetfieldScene): SceneError[] {
  const d = scene.dim;
  const out: SceneError[] = [...nonFinite(scene, [])];
  out.push(...box(scene.bounds.min, scene.bounds.max, ['bounds'], d));
  const firstElement = new Map<string, number>();
  for (const [k, e] of scene.elements.entries()) {
    const seen = firstElement.get(e.id);
    if (seen !== undefined)
      out.push({
        path: pointer(['elements', k, 'id']),
        message: `duplicate element id ${show(e.id)} (also at /elements/${seen}/id)`,
      });
    else firstElement.set(e.id, k);
    out.push(...element(e, ['elements', k], d));
  }
  const firstParticle = new Map<string, number>();
  for (const [i, p] of scene.particles.entries()) {
    const path = ['particles', i];
    if (p.id !== undefined) {
      const seen = firstParticle.get(p.id);
      if (seen !== undefined)
        out.push({
          path: pointer([...path, 'id']),
          message: `duplicate particle id ${show(p.id)} (also at /particles/${seen}/id)`,
        });
      else firstParticle.set(p.id, i);
    }
    for (const key of ['position', 'momentum', 'targetVelocity'] as const) {
      const v = p[key];
      if (v !== undefined) out.push(...vector(v, [...path, key], d));
    }
    for (const key of ['mu', 'targetGradient'] as const) {
      const m = p[key];
      if (m !== undefined) out.push(...matrix(m, [...path, key], d));
    }
    if (p.element !== undefined && !firstElement.has(p.element)) {
      out.push({
        path: pointer([...path, 'element']),
        message: `unknown element ${show(p.element)} (no element has this id)`,
      });
    }
  }
  if (scene.timeline !== undefined) out.push(...timeline(scene.timeline, d));
  return out;
}

/** Schema first, then (only for a schema-valid document) the semantic checks. */
export function checkScene(value: unknown): SceneValidation {
  const schema = validateScene(value);
  if (!schema.ok) return schema;
  const errors = semanticErrors(schema.scene);
  return errors.length === 0 ? schema : { ok: false, errors };
}
