/**
 * Schema validation of scene documents with ajv (Ajv2020) against shared/schema/scene.schema.json,
 * by the validator compiled at build time (frontend/build/sceneValidator.ts: the page may not
 * compile code at run time).
 * Error paths are JSON pointers by the rule of shared/schema/README.md: a missing or unexpected
 * property is reported at its own path, and ajv's "if" errors are skipped.
 */
import type { ErrorObject } from 'ajv/dist/2020';
import validate from 'virtual:scene-validator';
import type { JetfieldScene } from './generated/scene';

export interface SceneError {
  /** JSON pointer (RFC 6901) of the offending value; "" is the whole document. */
  readonly path: string;
  readonly message: string;
}

export type SceneValidation =
  | { readonly ok: true; readonly scene: JetfieldScene; readonly errors: readonly [] }
  | { readonly ok: false; readonly errors: readonly SceneError[] };

function escapePointerToken(token: string): string {
  return token.replace(/~/g, '~0').replace(/\//g, '~1');
}

/** The README's path of one ajv error. */
export function errorPath(error: ErrorObject): string {
  const params = error.params as { missingProperty?: string; additionalProperty?: string };
  const property = params.missingProperty ?? params.additionalProperty;
  return property === undefined
    ? error.instancePath
    : `${error.instancePath}/${escapePointerToken(property)}`;
}

function describe(error: ErrorObject): string {
  const params = error.params as { missingProperty?: string; additionalProperty?: string };
  if (params.missingProperty !== undefined) return `${params.missingProperty} is required`;
  if (params.additionalProperty !== undefined)
    return `${params.additionalProperty} is not allowed here`;
  if (error.keyword === 'not') return 'this property is not allowed here';
  return error.message ?? error.keyword;
}

/**
 * Validate `value` against the scene schema (schema only; the semantic checks of the README,
 * such as lengths equal to dim, are separate).
 *
 * Returns every error (deduplicated by path and message), in ajv's order.
 */
export function validateScene(value: unknown): SceneValidation {
  if (validate(value)) return { ok: true, scene: value as unknown as JetfieldScene, errors: [] };
  const seen = new Set<string>();
  const errors: SceneError[] = [];
  for (const error of validate.errors ?? []) {
    if (error.keyword === 'if') continue;
    const item = { path: errorPath(error), message: describe(error) };
    const id = `${item.path}\u0000${item.message}`;
    if (seen.has(id)) continue;
    seen.add(id);
    errors.push(item);
  }
  return { ok: false, errors };
}

/** One line naming the first error and how many more there are. */
export function formatSceneErrors(errors: readonly SceneError[]): string {
  if (errors.length === 0) return 'no errors';
  const [first] = errors;
  const more = errors.length > 1 ? ` (and ${errors.length - 1} more)` : '';
  return `${first.message} at ${first.path === '' ? '(document)' : first.path}${more}`;
}
