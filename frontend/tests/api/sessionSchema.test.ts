import Ajv2020Module from 'ajv/dist/2020';
import { describe, expect, it } from 'vitest';
import { parseServerMessage } from '../../src/api/sessionMessages';
import {
  EXAMPLES_DIR,
  exampleNames,
  messageExampleNames,
  readJson,
  SCHEMA_DIR,
} from './sessionExamples';

// ajv is CommonJS: under Node's ESM interop the class may sit on .default
const Ajv2020 =
  (Ajv2020Module as unknown as { default?: typeof Ajv2020Module }).default ?? Ajv2020Module;

function validator() {
  const ajv = new Ajv2020({ allErrors: true });
  ajv.addSchema(readJson<object>(SCHEMA_DIR + 'scene.schema.json'));
  return ajv.compile(readJson<object>(SCHEMA_DIR + 'session.schema.json'));
}

const VALID = messageExampleNames();
const INVALID = exampleNames(EXAMPLES_DIR + 'invalid/', '.json');

describe('session.schema.json against the shared examples', () => {
  const validate = validator();

  it('has an example of every message type', () => {
    expect(new Set(VALID.map((n) => readJson<{ type: string }>(EXAMPLES_DIR + n).type))).toEqual(
      new Set(['scene', 'solve', 'done', 'error']),
    );
    expect(INVALID.length).toBeGreaterThanOrEqual(3);
  });

  it.each(VALID)('accepts %s', (name) => {
    const ok = validate(readJson(EXAMPLES_DIR + name));
    expect(validate.errors ?? []).toEqual([]);
    expect(ok).toBe(true);
  });

  it.each(INVALID)('rejects invalid/%s', (name) => {
    expect(validate(readJson(EXAMPLES_DIR + 'invalid/' + name))).toBe(false);
  });
});

describe('parseServerMessage', () => {
  const serverExamples = VALID.filter(
    (n) => readJson<{ type: string }>(EXAMPLES_DIR + n).type !== 'scene',
  );

  it.each(serverExamples)('reads %s unchanged', (name) => {
    const body = readJson(EXAMPLES_DIR + name);
    expect(parseServerMessage(JSON.stringify(body))).toEqual(body);
  });

  it.each([
    ['not JSON', '{nope', /not JSON/],
    ['an array', '[1]', /not an object/],
    ['an unknown type', '{"type": "hello", "revision": 1}', /unknown type "hello"/],
    ['a done without lines', '{"type": "done", "revision": 1}', /done.lines/],
    ['a negative revision', '{"type": "solve", "revision": -1}', /solve.revision/],
  ])('refuses %s', (_, text, message) => {
    expect(() => parseServerMessage(text)).toThrow(message);
  });
});
