import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { checkScene } from '../../src/model/sceneSemantics';
import {
  alongSpacing,
  changedKeys,
  defaultForm,
  defaultSpacing,
  elementFromForm,
  formFromElement,
  GAP_WARN_SIGMA,
  gapWarning,
  SPACING_PER_SIGMA,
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

describe('default sampling and the gap warning', () => {
  it('samples a new curve, circle or helix by a spacing tied to sigma', () => {
    for (const dim of [2, 3] as const) {
      const form = defaultForm(dim);
      expect(form.sampling).toBe('spacing');
      expect(form.spacing).toBe(SPACING_PER_SIGMA * form.sigmaStart);
      expect(form.spacingFollowsSigma).toBe(true);
      const circle = elementFromForm({ ...form, type: 'circle' }, dim, 'c');
      expect(circle).toMatchObject({ sampling: { spacing: 0.4 }, sigma: 0.5 });
      expect(gapWarning(form, dim, [[0, 0, 0], [5, 0, 0]].map((p) => p.slice(0, dim)))).toBeNull();
    }
    expect(SPACING_PER_SIGMA).toBeGreaterThanOrEqual(0.75); // 1-jets stay well conditioned
    const profile = { ...defaultForm(2), sigmaProfile: true, sigmaStart: 0.2, sigmaEnd: 0.6 };
    expect(defaultSpacing(profile)).toBeCloseTo(SPACING_PER_SIGMA * 0.4, 12);
    // an element keeps its own sampling; one without sampling is sigma apart (the format's rule)
    const noSampling = { id: 'r', type: 'circle', center: [0, 0], radius: 1, sigma: 0.3 } as const;
    const form = formFromElement(noSampling as never, 2);
    expect(form).toMatchObject({ sampling: 'spacing', spacing: 0.3, spacingFollowsSigma: false });
  });

  it('warns when particles are more than 1.2 sigma apart, by spacing or by count', () => {
    const form = { ...defaultForm(2), type: 'circle' as const, radius: 1 };
    expect(gapWarning({ ...form, spacing: GAP_WARN_SIGMA * 0.5 }, 2)).toBeNull();
    expect(gapWarning({ ...form, spacing: 1 }, 2)).toBe(
      'particles 1 apart are 2 sigma: the flow breaks into eddies between particles (keep the ' +
        'spacing at most 1.2 sigma, e.g. 0.4)',
    );
    // 12 particles on a curve 12 long, sigma 0.5: about 2 sigma apart (the lumpy default of old)
    const curve = { ...defaultForm(2), sampling: 'count' as const, count: 12 };
    const points = [
      [-6, 0],
      [6, 0],
    ];
    expect(alongSpacing(curve, 2, points)).toBeCloseTo(12 / 11, 12);
    expect(gapWarning(curve, 2, points)).toMatch(/^particles 1.09 apart are 2.18 sigma: the flow/);
    expect(gapWarning({ ...curve, count: 30 }, 2, points)).toBeNull();
    // the smaller sigma of a profile decides; fills have no gap warning
    const grown = { ...form, spacing: 0.5, sigmaProfile: true, sigmaStart: 0.3, sigmaEnd: 1 };
    expect(gapWarning(grown, 2)).toMatch(/1.67 sigma/);
    expect(gapWarning({ ...defaultForm(2), type: 'grid', spacing: 5 }, 2)).toBeNull();
    // a helix by count: its length is turns x one turn's
    const helix = { ...defaultForm(3), sampling: 'count' as const, count: 10 };
    const turn = Math.hypot(2 * Math.PI * helix.radius, helix.pitch);
    expect(alongSpacing(helix, 3)).toBeCloseTo((helix.turns * turn) / 10, 12);
  });
});

