import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { checkScene } from '../../src/model/sceneSemantics';
import {
  changedKeys,
  defaultForm,
  elementFromForm,
  formFromElement,
} from '../../src/panels/generatorForm';

const example = (name: string) =>
  JSON.parse(readFileSync(new URL(`../../../examples/${name}.json`, import.meta.url), 'utf8'));

describe('generator form', () => {
  it('reproduces the thesis tornado and twisting curve elements', () => {
    for (const name of ['tornado', 'curve-twist']) {
      const scene = example(name);
      const element = scene.elements[0];
      const form = formFromElement(element, scene.dim);
      const rebuilt = elementFromForm(form, scene.dim, element.id, {
        controlPoints: element.controlPoints,
      });
      expect(rebuilt).toEqual(element);
    }
  });

  it('makes schema-valid elements of every type, 2D and 3D', () => {
    for (const dim of [2, 3] as const) {
      const bounds =
        dim === 2 ? { min: [-3, -3], max: [3, 3] } : { min: [-3, -3, -3], max: [3, 3, 3] };
      for (const type of ['curve', 'circle', 'helix', 'grid', 'poisson'] as const) {
        if (type === 'helix' && dim === 2) continue;
        const form = { ...defaultForm(dim), type, order: 1 as const, spacing: 1 };
        form.weights[dim === 2 ? 'spin' : 'Rz'] = 1.5;
        const controlPoints =
          dim === 2
            ? [
                [0, 0],
                [1, 1],
              ]
            : [
                [0, 0, 0],
                [1, 1, 0],
              ];
        const element = elementFromForm(form, dim, `${type}1`, { controlPoints, box: bounds });
        const scene = {
          schemaVersion: 1,
          dim,
          kernel: { a: 1 },
          bounds,
          particles: [],
          elements: [element],
        };
        const result = checkScene(scene);
        expect(result.ok, `${dim}D ${type}: ${JSON.stringify(result)}`).toBe(true);
        expect(element.gradient?.terms).toEqual([{ name: dim === 2 ? 'spin' : 'Rz', weight: 1.5 }]);
      }
    }
  });

  it('refuses a curve with fewer than two points and a 2D helix', () => {
    expect(() => elementFromForm(defaultForm(2), 2, 'c', { controlPoints: [[0, 0]] })).toThrow(
      /at least 2/,
    );
    expect(() => elementFromForm({ ...defaultForm(2), type: 'helix' }, 2, 'h')).toThrow(/3D/);
  });

  it('drops the gradient for 0-jets and names the changed keys', () => {
    const form = { ...defaultForm(3), type: 'helix' as const };
    const zero = elementFromForm(form, 3, 'h');
    expect('gradient' in zero).toBe(false);
    const one = elementFromForm({ ...form, order: 1, radius: 2 }, 3, 'h');
    expect(changedKeys(zero, one).sort()).toEqual(['gradient', 'order', 'radius']);
  });
});
