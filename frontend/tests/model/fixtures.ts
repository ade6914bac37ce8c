/**
 * A small 2D scene with every particle kind and element kind the commands touch (built in code).
 */
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { EditorDocument, type JetfieldScene } from '../../src/model/document';

export const EXAMPLES = fileURLToPath(new URL('../../../shared/schema/examples/', import.meta.url));

export function readExample(name: string): JetfieldScene {
  return JSON.parse(readFileSync(`${EXAMPLES}valid/${name}`, 'utf8')) as JetfieldScene;
}

export function fixtureScene(): JetfieldScene {
  return {
    schemaVersion: 1,
    dim: 2,
    kernel: { a: 1 },
    bounds: { min: [-3, -3], max: [3, 3] },
    particles: [
      { position: [0, 0], sigma: 0.5, order: 0, momentum: [1, 0] },
      {
        position: [1, 1],
        sigma: 0.4,
        order: 1,
        momentum: [0, 0],
        mu: [
          [0, -1],
          [1, 0],
        ],
        id: 'spinner',
      },
      {
        position: [-1, 0.5],
        sigma: 0.3,
        order: 1,
        targetVelocity: [0, 1],
        targetGradient: [
          [0, -2],
          [2, 0],
        ],
      },
      {
        position: [2, -2],
        sigma: 0.4,
        order: 0,
        momentum: [0.1, 0.2],
        element: 'loop',
        id: 'loop-0',
      },
    ],
    elements: [
      {
        id: 'loop',
        type: 'curve',
        order: 1,
        controlPoints: [
          [-1, -1],
          [1, -1],
          [1, 1],
        ],
        closed: true,
        sigma: 0.5,
        gradient: { terms: [{ name: 'spin', weight: 1 }] },
      },
      { id: 'ring', type: 'circle', center: [0, 0], radius: 2, sigma: { start: 0.4, end: 0.8 } },
      { id: 'lattice', type: 'grid', min: [-2, 2], max: [-1, 2.8], counts: [3, 2], sigma: 0.4 },
    ],
  };
}

/** A document on the fixture: particles p1..p4, elements e5..e7 (keys are handed out in order). */
export function fixtureDoc(): EditorDocument {
  return new EditorDocument(fixtureScene());
}
