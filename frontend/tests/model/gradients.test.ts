import { describe, expect, it } from 'vitest';
import type { TemplateName } from '../../src/model/generated/scene';
import {
  controlsFromMatrix2D,
  describeTraceRemoval,
  matrixFromControls2D,
  matrixFromTerms,
  removeTrace,
  TABLE_3D,
  TEMPLATES,
  termsFromControls2D,
  termsFromTable3D,
} from '../../src/model/gradients';

const TOL = 1e-12;
const vorticity2D = (g: number[][]) => g[1][0] - g[0][1];
const trace = (g: number[][]) => g.reduce((s, row, i) => s + row[i], 0);
const expectClose = (a: number[][], b: readonly (readonly number[])[]) =>
  a.forEach((row, i) => row.forEach((x, l) => expect(Math.abs(x - b[i][l])).toBeLessThan(TOL)));

describe('2D controls', () => {
  it.each([
    [1, 0, 0],
    [-2.5, 0.3, 0],
    [0, 1.2, -0.7],
    [0.4, -0.1, 2],
  ])(
    'spin %f, stretch %f, shear %f have that vorticity, diagonal and symmetric shear, trace 0',
    (spin, stretch, shear) => {
      const g = matrixFromControls2D({ spin, stretch, shear });
      expect(Math.abs(vorticity2D(g) - spin)).toBeLessThan(TOL);
      expect(Math.abs(g[0][0] - stretch)).toBeLessThan(TOL);
      expect(Math.abs((g[0][1] + g[1][0]) / 2 - shear)).toBeLessThan(TOL);
      expect(Math.abs(trace(g))).toBeLessThan(TOL);
      const back = controlsFromMatrix2D(g);
      expect(
        Math.abs(back.spin - spin) +
          Math.abs(back.stretch - stretch) +
          Math.abs(back.shear - shear),
      ).toBeLessThan(TOL);
      expect(Math.abs(back.trace)).toBeLessThan(TOL);
      // the same gradient as schema template terms
      expectClose(matrixFromTerms(2, termsFromControls2D({ spin, stretch, shear })), g);
    },
  );

  it('makes a positive spin turn counter-clockwise: u = G x at (1, 0) points to +y', () => {
    const g = matrixFromControls2D({ spin: 2, stretch: 0, shear: 0 });
    expect([g[0][0] * 1, g[1][0] * 1]).toEqual([0, 1]);
  });

  it('reads a matrix with a trace: the trace is reported and left out of the controls', () => {
    const back = controlsFromMatrix2D([
      [3, 1],
      [2, 1],
    ]);
    expect(back).toEqual({ spin: 1, stretch: 1, shear: 1.5, trace: 4 });
    const g = matrixFromControls2D(back);
    expectClose(
      g,
      removeTrace([
        [3, 1],
        [2, 1],
      ]).matrix,
    );
  });
});

describe('3D table (thesis Table 4.1)', () => {
  it('lists the nine schema templates, each trace-free, with the stated non-zeros', () => {
    expect(TABLE_3D.map((r) => r.name)).toEqual([
      'Sxy',
      'Sxz',
      'Syz',
      'Rx',
      'Ry',
      'Rz',
      'Sh1',
      'Sh2',
      'Sh3',
    ]);
    for (const row of TABLE_3D) expect(trace(row.matrix.map((r) => [...r]))).toBe(0);
    expect(TEMPLATES.Sh2[1][2]).toBe(1);
    expect(TEMPLATES.Sh3[0][2]).toBe(1);
    // rotations are antisymmetric, scales diagonal
    for (const name of ['Rx', 'Ry', 'Rz'] as TemplateName[]) {
      const m = TEMPLATES[name];
      m.forEach((row, i) => row.forEach((x, l) => expect(x + m[l][i]).toBe(0)));
    }
  });

  it('spans the trace-free 3x3 matrices: weights are recovered from the sum', () => {
    const weights = { Sxy: 0.5, Syz: -1, Rx: 2, Ry: 0.25, Rz: -0.75, Sh1: 1, Sh3: -2 };
    const g = matrixFromTerms(3, termsFromTable3D(weights));
    expect(Math.abs(trace(g))).toBeLessThan(TOL);
    // read back: off-diagonal pairs give rotation and shear, the diagonal the scales
    expect(g[2][1] - g[1][2]).toBeCloseTo(2 * weights.Rx, 12); // Rx: -1 at [1][2], +1 at [2][1]
    expect(g[1][0] - g[0][1]).toBeCloseTo(2 * weights.Rz - weights.Sh1, 12);
    expect(g[0][0]).toBeCloseTo(weights.Sxy, 12);
    expect(g[2][2]).toBeCloseTo(-weights.Syz, 12);
    expect(termsFromTable3D({ Rx: 0, Ry: 1 })).toEqual([{ name: 'Ry', weight: 1 }]);
  });

  it('adds the raw matrix and refuses names of the other dimension', () => {
    const g = matrixFromTerms(
      3,
      [{ name: 'Rz', weight: 1 }],
      [
        [0, 0, 0],
        [0, 0, 0],
        [1, 0, 0],
      ],
    );
    expect(g).toEqual([
      [0, -1, 0],
      [1, 0, 0],
      [1, 0, 0],
    ]);
    expect(() => matrixFromTerms(3, [{ name: 'spin', weight: 1 }])).toThrow(
      /terms\[0\]\.name "spin" is not a 3D template/,
    );
    expect(() => matrixFromTerms(2, [{ name: 'Rx', weight: 1 }])).toThrow(/not a 2D template/);
  });
});

describe('removeTrace', () => {
  it.each([
    [
      [
        [1, 2],
        [3, 5],
      ],
    ],
    [
      [
        [1, 0, 2],
        [0, 4, 0],
        [1, 1, -2],
      ],
    ],
  ])('removes trace/d from the diagonal of %j and reports it', (m) => {
    const r = removeTrace(m);
    const d = m.length;
    expect(Math.abs(trace(r.matrix))).toBeLessThan(TOL);
    expect(r.trace).toBeCloseTo(trace(m), 12);
    expect(r.removed).toBeCloseTo(trace(m) / d, 12);
    r.matrix.forEach((row, i) =>
      row.forEach((x, l) => expect(x).toBeCloseTo(m[i][l] - (i === l ? r.removed : 0), 12)),
    );
    expect(describeTraceRemoval(r)).toMatch(/^trace .* removed/);
  });

  it('says nothing for a trace-free matrix and refuses a non-square one', () => {
    expect(
      describeTraceRemoval(
        removeTrace([
          [0, 1],
          [0, 0],
        ]),
      ),
    ).toBe('');
    expect(() =>
      removeTrace([
        [1, 2, 3],
        [4, 5, 6],
      ]),
    ).toThrow(/matrix must be a 2x2 matrix/);
  });
});
