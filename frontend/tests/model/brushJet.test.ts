import { describe, expect, it } from 'vitest';
import {
  brushMu,
  inFrame,
  loneJetMu,
  strokeFrame,
  templateGradient,
  traceFreeBasis,
} from '../../src/model/brushJet';
import { JetField } from '../../src/model/jetField';

type Mat = number[][];
const transpose = (m: Mat) => m.map((_, i) => m.map((row) => row[i]));
const close = (a: Mat, b: Mat, digits = 10) =>
  a.forEach((row, i) => row.forEach((x, l) => expect(x).toBeCloseTo(b[i][l], digits)));

/** The gradient at the centre of a lone 1-jet, by the browser's field evaluation. */
function centreGradient(mu: Mat, sigma: number, dim: 2 | 3, a = 1): Mat {
  const o = new Array<number>(dim).fill(0);
  const g = new JetField([{ position: o, momentum: o, mu, sigma }], { dim, a, tol: 0 }).sample(o)
    .gradient;  // prettier-ignore
  return o.map((_, i) => o.map((__, l) => g[i * dim + l]));
}

describe('brushJet', () => {
  it('the trace-free basis is orthonormal and trace-free', () => {
    for (const dim of [2, 3] as const) {
      const basis = traceFreeBasis(dim);
      expect(basis).toHaveLength(dim * dim - 1);
      basis.forEach((e, f) => {
        expect(e.reduce((s, row, i) => s + row[i], 0)).toBeCloseTo(0, 14);
        basis.forEach((g, k) => {
          const dot = e.flat().reduce((s, x, j) => s + x * g.flat()[j], 0);
          expect(dot).toBeCloseTo(f === k ? 1 : 0, 14);
        });
      });
    }
  });

  it('solves the mu whose lone 1-jet has the target gradient, not -G (conventions.md)', () => {
    const sigma = 0.5;
    const s = 1 / sigma ** 2;
    const g: Mat = [
      [0.3, -1.2],
      [0.4, -0.3],
    ];
    const mu = loneJetMu(g, sigma, 2, 1);
    close(centreGradient(mu, sigma, 2), g);
    // 2D closed form: grad u(q) = 2 s (3 mu - mu^T)
    const closed = mu.map((row, i) => row.map((x, l) => 2 * s * (3 * x - transpose(mu)[i][l])));
    close(closed, g);
    expect(mu[0][1]).not.toBeCloseTo(-g[0][1], 3);
    const g3: Mat = [
      [0.2, 0.5, -0.1],
      [-0.7, 0.1, 0.3],
      [0.4, 0, -0.3],
    ];
    const mu3 = loneJetMu(g3, 0.7, 3, 1);
    close(centreGradient(mu3, 0.7, 3), g3);
    expect(mu3[0][0] + mu3[1][1] + mu3[2][2]).toBeCloseTo(0, 12);
    // a < 1 too: the same collocation
    close(centreGradient(loneJetMu(g, sigma, 2, 0.3), sigma, 2, 0.3), g);
  });

  it('spin CCW turns the fluid counter-clockwise, CW the other way, at the strength', () => {
    const ccw = templateGradient('spin-ccw', 2, 2, [1, 0]);
    // vorticity du_y/dx - du_x/dy = 2 * strength for the spin template
    expect(ccw[1][0] - ccw[0][1]).toBeCloseTo(4, 14);
    const cw = templateGradient('spin-cw', 2, 2, [0.3, -0.8]);
    expect(cw[1][0] - cw[0][1]).toBeCloseTo(-4, 14);
    // 3D: about the drawing plane's normal z
    const spin3 = templateGradient('spin-ccw', 1, 3, [1, 1]);
    expect(spin3[1][0] - spin3[0][1]).toBeCloseTo(2, 14);
    expect(spin3[2].every((x) => x === 0)).toBe(true);
  });

  it('stretch and shear turn with the stroke: stretch along the stroke, squeeze across', () => {
    const g = templateGradient('stretch', 1.5, 2, [0, 3]); // stroke going +y
    close(g, [
      [-1.5, 0],
      [0, 1.5],
    ], 14);  // prettier-ignore
    const shear = templateGradient('shear', 1, 2, [1, 0]);
    close(shear, [
      [0, 1],
      [0, 0],
    ], 14);  // prettier-ignore
    const frame = strokeFrame([1, 1], 3);
    close(inFrame(frame, [[1, 0, 0], [0, 0, 0], [0, 0, 0]]), [
      [0.5, 0.5, 0],
      [0.5, 0.5, 0],
      [0, 0, 0],
    ], 14);  // prettier-ignore
  });

  it("the brushed particle's mu turns with the stroke and meets the placed template", () => {
    const scenery = { dim: 2 as const, a: 1 };
    const muAt = brushMu({ kind: '1-jet', template: 'stretch', strength: 0.8 }, 0.4, scenery)!;
    for (const direction of [[1, 0], [0, 1], [-1, 2]]) {
      const target = templateGradient('stretch', 0.8, 2, direction);
      close(centreGradient(muAt(direction), 0.4, 2), target);
      close(muAt(direction), loneJetMu(target, 0.4, 2, 1));
    }
    expect(brushMu({ kind: '0-jet' }, 0.4, scenery)).toBeNull();
    expect(() => templateGradient('spin-ccw', NaN, 2, [1, 0])).toThrow('strength');
  });
});
