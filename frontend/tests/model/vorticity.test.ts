import { describe, expect, it } from 'vitest';
import { JetField } from '../../src/model/jetField';
import { divergence, vorticity2D, vorticity3D } from '../../src/model/vorticity';

/** Central differences of the velocity: grad[i * d + l] = du_i / dx_l. */
function numericGradient(field: JetField, point: number[], h = 1e-5): number[] {
  const d = field.dim;
  const grad = new Array<number>(d * d).fill(0);
  for (let l = 0; l < d; l++) {
    const plus = [...point];
    const minus = [...point];
    plus[l] += h;
    minus[l] -= h;
    const up = field.velocityAt(plus);
    const down = field.velocityAt(minus);
    for (let i = 0; i < d; i++) grad[i * d + l] = (up[i] - down[i]) / (2 * h);
  }
  return grad;
}

describe('vorticity of a lone spinning 1-jet', () => {
  // conventions.md: at the centre grad u = 2 s (3 mu - mu^T) in 2D, s (4 mu - mu^T) in 3D, so
  // an antisymmetric mu (a spin) gives grad u = 8 s mu in 2D and 5 s mu in 3D
  const sigma = 0.7;
  const s = 1 / (sigma * sigma);
  const m = 0.3;

  it('2D: 16 s m at the centre, counter-clockwise positive', () => {
    const field = new JetField(
      [{ position: [0.2, -0.1], sigma, momentum: [0, 0], mu: [[0, -m], [m, 0]] }],
      { dim: 2, a: 1 },
    );
    const omega = vorticity2D(field.sample([0.2, -0.1]).gradient);
    expect(omega).toBeCloseTo(16 * s * m, 10);
    expect(omega).toBeGreaterThan(0);
    // the transposed mu spins the other way
    const reversed = new JetField(
      [{ position: [0, 0], sigma, momentum: [0, 0], mu: [[0, m], [-m, 0]] }],
      { dim: 2, a: 1 },
    );
    expect(vorticity2D(reversed.sample([0, 0]).gradient)).toBeCloseTo(-16 * s * m, 10);
  });

  it('3D: (0, 0, 10 s m) at the centre for a spin about z', () => {
    const mu = [
      [0, -m, 0],
      [m, 0, 0],
      [0, 0, 0],
    ];
    const field = new JetField([{ position: [0, 0, 0], sigma, momentum: [0, 0, 0], mu }], {
      dim: 3,
      a: 1,
    });
    const omega = vorticity3D(field.sample([0, 0, 0]).gradient);
    expect(omega[0]).toBeCloseTo(0, 12);
    expect(omega[1]).toBeCloseTo(0, 12);
    expect(omega[2]).toBeCloseTo(10 * s * m, 10);
  });

  it('away from the centre it matches finite differences of the velocity, div u = 0', () => {
    const field3 = new JetField(
      [
        {
          position: [0.1, 0, -0.2],
          sigma,
          momentum: [0.4, -0.2, 0.1],
          mu: [
            [0, -m, 0.2],
            [m, 0, 0.1],
            [-0.3, 0.05, 0],
          ],
        },
        { position: [-0.5, 0.4, 0.3], sigma: 0.5, momentum: [0, 0.7, 0] },
      ],
      { dim: 3, a: 1 },
    );
    for (const point of [
      [0.5, 0.2, -0.1],
      [-0.3, 0.1, 0.4],
    ]) {
      const exact = vorticity3D(field3.sample(point).gradient);
      const numeric = vorticity3D(numericGradient(field3, point));
      for (let i = 0; i < 3; i++) expect(exact[i]).toBeCloseTo(numeric[i], 6);
      expect(divergence(field3.sample(point).gradient, 3)).toBeCloseTo(0, 10);
    }
    const field2 = new JetField(
      [{ position: [0, 0], sigma, momentum: [0.5, 0.2], mu: [[0.1, -m], [m, -0.1]] }],
      { dim: 2, a: 1 },
    );
    const point = [0.4, -0.3];
    expect(vorticity2D(field2.sample(point).gradient)).toBeCloseTo(
      vorticity2D(numericGradient(field2, point)),
      6,
    );
  });
});
