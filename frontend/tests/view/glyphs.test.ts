import { describe, expect, it } from 'vitest';
import { boxEdges } from '../../src/view/guideLayer';
import { glyphDetail, glyphOf, spinSign, THIN_GLYPHS_ABOVE } from '../../src/view/glyphs';
import { reportLines } from '../../src/view/reportView';

describe('glyphs', () => {
  it('colours by the sign of the vorticity (2D: G10 - G01; 3D: along the velocity)', () => {
    expect(
      spinSign(
        [
          [0, -1],
          [1, 0],
        ],
        null,
      ),
    ).toBe(1);
    expect(
      spinSign(
        [
          [0, 1],
          [-1, 0],
        ],
        null,
      ),
    ).toBe(-1);
    expect(
      spinSign(
        [
          [1, 0],
          [0, -1],
        ],
        null,
      ),
    ).toBe(0);
    const rz = [
      [0, -1, 0],
      [1, 0, 0],
      [0, 0, 0],
    ];
    expect(spinSign(rz, [0, 0, 1])).toBe(1);
    expect(spinSign(rz, [0, 0, -2])).toBe(-1);
    expect(spinSign(undefined, null)).toBe(0);
  });

  it('draws the target velocity of constrained particles and pads 2D to z = 0', () => {
    const g = glyphOf({
      position: [1, 2],
      sigma: 0.5,
      order: 1,
      targetVelocity: [0, 2],
      targetGradient: [
        [0, 1],
        [-1, 0],
      ],
    });
    expect(g.position).toEqual([1, 2, 0]);
    expect(g.arrow).toEqual([0, 2, 0]);
    expect(g.spin).toBe(-1);
    expect(glyphOf({ position: [0, 0], sigma: 1, order: 0, momentum: [0, 0] }).arrow).toBeNull();
  });

  it('outlines a rectangle with 4 edges and a box with 12', () => {
    expect(boxEdges({ min: [0, 0], max: [1, 1] })).toHaveLength(4 * 6);
    const edges = boxEdges({ min: [0, 0, 0], max: [1, 2, 3] });
    expect(edges).toHaveLength(12 * 6);
    for (let k = 0; k < edges.length; k += 6) {
      const changed = [0, 1, 2].filter((i) => edges[k + i] !== edges[k + 3 + i]);
      expect(changed).toHaveLength(1); // every edge runs along one axis
    }
  });
});

describe('reportLines', () => {
  it('shows residual, condition, max |div u|, removed traces and warnings', () => {
    const lines = reportLines({
      particles: 3,
      constrained: 2,
      free: 1,
      warnings: ['ill-conditioned'],
      residual: 1.234e-9,
      condition: 45.6,
      maxDivergence: 0.0123,
      removedTrace: [{ source: '/particles/0', trace: 0.5 }],
    });
    const by = Object.fromEntries(lines.map((l) => [l.key, l.value]));
    expect(by.particles).toBe('3 (2 constrained, 1 free)');
    expect(by.residual).toBe('1.23e-9');
    expect(by.condition).toBe('4.56e+1');
    expect(by.divergence).toBe('1.23e-2');
    expect(by.trace).toContain('/particles/0');
    expect(by.warning).toBe('ill-conditioned');
  });
});

describe('glyphDetail', () => {
  const all = { dots: true, sigma: true, arrows: true };
  it('keeps every glyph up to the threshold and thins past it to small dots', () => {
    expect(glyphDetail(THIN_GLYPHS_ABOVE, all)).toMatchObject({
      dots: true,
      sigma: true,
      arrows: true,
      dotScale: 1,
      thinned: false,
    });
    const thin = glyphDetail(THIN_GLYPHS_ABOVE + 1, all);
    expect(thin).toMatchObject({ dots: true, sigma: false, arrows: false, thinned: true });
    expect(thin.dotScale).toBeLessThan(1);
  });
  it('follows the toggles', () => {
    expect(glyphDetail(3, { dots: false, sigma: true, arrows: false })).toMatchObject({
      dots: false,
      sigma: true,
      arrows: false,
    });
  });
});
