import { readdirSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { formatSceneErrors, validateScene } from '../../src/model/validateScene';

const EXAMPLES = fileURLToPath(new URL('../../../shared/schema/examples/', import.meta.url));
const read = (path: string): unknown => JSON.parse(readFileSync(path, 'utf8'));
const names = (dir: string, filter: (n: string) => boolean) =>
  readdirSync(EXAMPLES + dir)
    .filter(filter)
    .sort();

const VALID = names('valid', (n) => n.endsWith('.json'));
const INVALID = names('invalid', (n) => n.endsWith('.json') && !n.endsWith('.expected.json'));
interface Expected {
  path: string;
  schemaOnly: boolean;
  defect: string;
}
const expected = (name: string) =>
  read(`${EXAMPLES}invalid/${name.replace(/\.json$/, '.expected.json')}`) as Expected;
const SCHEMA_ONLY = INVALID.filter((n) => expected(n).schemaOnly);
const SEMANTIC = INVALID.filter((n) => !expected(n).schemaOnly);

describe('validateScene against shared/schema/examples', () => {
  it('finds the examples', () => {
    expect(VALID.length).toBeGreaterThanOrEqual(5);
    expect(SCHEMA_ONLY.length).toBeGreaterThanOrEqual(10);
    expect(SEMANTIC.length).toBeGreaterThanOrEqual(5);
  });

  it.each(VALID)('accepts valid/%s', (name) => {
    const result = validateScene(read(`${EXAMPLES}valid/${name}`));
    expect(result.errors).toEqual([]);
    expect(result.ok).toBe(true);
  });

  it.each(SCHEMA_ONLY)('rejects invalid/%s with every error at the recorded path', (name) => {
    const result = validateScene(read(`${EXAMPLES}invalid/${name}`));
    expect(result.ok).toBe(false);
    expect(result.errors.length).toBeGreaterThan(0);
    expect(new Set(result.errors.map((e) => e.path))).toEqual(new Set([expected(name).path]));
  });

  it.each(SEMANTIC)(
    'lets the schema accept invalid/%s (only semantic checks reject it)',
    (name) => {
      expect(validateScene(read(`${EXAMPLES}invalid/${name}`)).errors).toEqual([]);
    },
  );
});

describe('error paths and messages', () => {
  const base = read(`${EXAMPLES}valid/free_0jets_2d.json`) as Record<string, unknown>;

  it('reports a missing property at its own path and names it', () => {
    const { kernel: _kernel, ...rest } = base;
    const result = validateScene(rest);
    expect(result.errors).toEqual([{ path: '/kernel', message: 'kernel is required' }]);
    expect(formatSceneErrors(result.errors)).toBe('kernel is required at /kernel');
  });

  it('escapes ~ and / in property names (RFC 6901)', () => {
    const result = validateScene({ ...base, 'a/b~c': 1 });
    expect(result.errors.map((e) => e.path)).toEqual(['/a~1b~0c']);
  });

  it('reports a non-object document at the root', () => {
    const result = validateScene(42);
    expect(result.ok).toBe(false);
    expect(result.errors.map((e) => e.path)).toEqual(['']);
    expect(formatSceneErrors(result.errors)).toMatch(/at \(document\)$/);
  });
});
