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
