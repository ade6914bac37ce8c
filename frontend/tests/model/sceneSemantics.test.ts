import { readdirSync, readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import type { JetfieldScene } from '../../src/model/document';
import { checkScene, semanticErrors } from '../../src/model/sceneSemantics';
import { EXAMPLES, fixtureScene } from './fixtures';

const read = (path: string): unknown => JSON.parse(readFileSync(path, 'utf8'));
const VALID = readdirSync(`${EXAMPLES}valid`)
  .filter((n) => n.endsWith('.json'))
  .sort();
const INVALID = readdirSync(`${EXAMPLES}invalid`)
  .filter((n) => n.endsWith('.json') && !n.endsWith('.expected.json'))
  .sort();
const expected = (name: string) =>
  read(`${EXAMPLES}invalid/${name.replace(/\.json$/, '.expected.json')}`) as {
    path: string;
    schemaOnly: boolean;
  };

describe('checkScene against shared/schema/examples', () => {
  it.each(VALID)('accepts valid/%s', (name) => {
    expect(checkScene(read(`${EXAMPLES}valid/${name}`)).errors).toEqual([]);
  });

  it.each(INVALID)('rejects invalid/%s with its first error at the recorded path', (name) => {
    const result = checkScene(read(`${EXAMPLES}invalid/${name}`));
    expect(result.ok).toBe(false);
    expect(result.errors[0].path).toBe(expected(name).path);
    if (!expected(name).schemaOnly)
      expect(result.errors.map((e) => e.path)).toEqual([expected(name).path]);
  });
});

describe('semanticErrors beyond the examples', () => {
  it.each([
    [
      'a NaN sigma',
      (s: JetfieldScene) => void (s.particles[0].sigma = Number.NaN),
      '/particles/0/sigma',
    ],
    [
      'a zero helix axis',
      (s: JetfieldScene) =>
        void (s.elements = [
          {
            id: 'h',
            type: 'helix',
            center: [0, 0, 0],
            axis: [0, 0, 0],
            radius: 1,
            pitch: 1,
            turns: 1,
            sigma: 0.3,
          },
        ]),
      '/elements/0/axis',
    ],
    [
      'equal control points',
      (s: JetfieldScene) =>
        void (s.elements = [
          {
            id: 'c',
            type: 'curve',
            controlPoints: [
              [1, 1, 1],
              [1, 1, 1],
            ],
            sigma: 0.3,
          },
        ]),
      '/elements/0/controlPoints',
    ],
    [
      'a 2-row target gradient in 3D',
      (s: JetfieldScene) =>
        void (s.particles[0] = {
          position: [0, 0, 0],
          sigma: 1,
          order: 1,
          targetVelocity: [0, 0, 0],
          targetGradient: [
            [0, 0],
            [0, 0],
          ],
        }),
      '/particles/0/targetGradient',
    ],
  ])('reports %s at its path', (_, mutate, path) => {
    const scene: JetfieldScene = {
      ...fixtureScene(),
      dim: 3,
      bounds: { min: [-1, -1, -1], max: [1, 1, 1] },
      elements: [],
      particles: [{ position: [0, 0, 0], sigma: 1, order: 0, momentum: [1, 0, 0] }],
    };
    expect(semanticErrors(scene)).toEqual([]);
    mutate(scene);
    expect(semanticErrors(scene).map((e) => e.path)).toEqual([path]);
  });
});

describe('semanticErrors of a timeline (as jetsolve/scene/timeline.py)', () => {
  type Keys = NonNullable<JetfieldScene['timeline']>['keys'];
  const state = (id: string) => ({ id, position: [0, 0], momentum: [1, 0], sigma: 1 });
  const withKeys = (keys: unknown): JetfieldScene => ({
    ...fixtureScene(),
    dim: 2,
    bounds: { min: [-1, -1], max: [1, 1] },
    elements: [],
    particles: [],
    timeline: { keys: keys as Keys },
  });
  const errors = (keys: unknown) => semanticErrors(withKeys(keys));

  it('accepts keys at distinct times holding the same ids', () => {
    expect(errors([{ time: 0, particles: [state('a'), state('b')] },
      { time: 1, particles: [state('b'), state('a')] }])).toEqual([]);
  });

  it.each([
    [
      'a 3-number position',
      [{ time: 0, particles: [{ ...state('a'), position: [0, 0, 0] }] }],
      ['/timeline/keys/0/particles/0/position'],
    ],
    [
      'a 2-number momentum in a key after the first',
      [
        { time: 0, particles: [state('a')] },
        { time: 1, particles: [{ ...state('a'), momentum: [1] }] },
      ],
      ['/timeline/keys/1/particles/0/momentum'],
    ],
    [
      'a 3-row mu',
      [{ time: 0, particles: [{ ...state('a'), mu: [[0, 0], [0, 0], [0, 0]] }] }],
      ['/timeline/keys/0/particles/0/mu'],
    ],
    [
      'a short mu row',
      [{ time: 0, particles: [{ ...state('a'), mu: [[0, 0], [0]] }] }],
      ['/timeline/keys/0/particles/0/mu/1'],
    ],
    [
      'two keys at one time (at the second)',
      [{ time: 0.5, particles: [state('a')] }, { time: 0.5, particles: [state('a')] }],
      ['/timeline/keys/1/time'],
    ],
    [
      'a duplicate id within a key (at the second, and no id-set error for it)',
      [{ time: 0, particles: [state('a')] }, { time: 1, particles: [state('a'), state('a')] }],
      ['/timeline/keys/1/particles/1/id'],
    ],
    [
      'a key without a particle of the first key (at its particles)',
      [{ time: 0, particles: [state('a'), state('b')] }, { time: 1, particles: [state('a')] }],
      ['/timeline/keys/1/particles'],
    ],
    [
      'a key with a particle the first key has not (at its id)',
      [{ time: 0, particles: [state('a')] }, { time: 1, particles: [state('a'), state('c')] }],
      ['/timeline/keys/1/particles/1/id'],
    ],
    [
      'a renamed particle (missing and extra)',
      [{ time: 0, particles: [state('a')] }, { time: 1, particles: [state('z')] }],
      ['/timeline/keys/1/particles', '/timeline/keys/1/particles/0/id'],
    ],
  ])('reports %s', (_, keys, paths) => {
    expect(errors(keys).map((e) => e.path)).toEqual(paths);
  });

  it('says which key and particle the others are compared with', () => {
    const [missing] = errors([{ time: 0, particles: [state('a'), state('b')] },
      { time: 1, particles: [state('a')] }]);
    expect(missing.message).toContain('"b"');
    expect(missing.message).toContain('/timeline/keys/0');
    const [twice] = errors([{ time: 2, particles: [state('a')] },
      { time: 2, particles: [state('a')] }]);
    expect(twice.message).toBe('two keys at time 2 (also /timeline/keys/0/time)');
  });

  it('runs after the schema in checkScene', () => {
    const scene = withKeys([
      { time: 0, particles: [state('a')] },
      { time: 0, particles: [state('a')] },
    ]);
    const result = checkScene(scene);
    expect(result.ok).toBe(false);
    expect(result.errors.map((e) => e.path)).toEqual(['/timeline/keys/1/time']);
  });
});
