/**
 * The Hamiltonian motion of the brush's scattered particles (free 0-jets) in the browser, as
 * backend/jetsolve/dynamics/hamiltonian.py has it for 0-jets: q' = u(q), p'_m = -p_i du_i/dx_m
 * at q, u the whole field (model/jetField.ts) of the held particles (the design, still), the
 * driven ones (the brushed particle, where the stroke has it) and the scattered ones themselves.
 * With one shared sigma this p' is exactly -dH/dq of H = 1/2 sum (p . u(q) + mu : grad u(q));
 * with mixed sigmas it is the same field-following form. RK4 in substeps of at most `maxStep`.
 */
import { type FieldParticle, JetField } from './jetField';

export interface MovingState {
  readonly position: number[];
  readonly momentum: number[];
}

export interface MotionScenery {
  readonly dim: 2 | 3;
  readonly a: number;
}

/** The driven particles at one instant (the brushed one where the stroke has it). */
export type Surroundings = (seconds: number) => readonly FieldParticle[];

/**
 * q' and p' of the moving 0-jets (size sigma) among `others`, and in the field `held` of the
 * particles that stay where they are (built once: the design).
 */
export function scatterRates(
  moving: readonly MovingState[],
  others: readonly FieldParticle[],
  sigma: number,
  scenery: MotionScenery,
  held: JetField | null = null,
): MovingState[] {
  const own = moving.map((m) => ({ position: m.position, momentum: m.momentum, sigma }));
  // a few particles: every pair summed (tol 0), no cut-off to find on every stage
  const field = new JetField([...others, ...own], { dim: scenery.dim, a: scenery.a, tol: 0 });
  const d = scenery.dim;
  return moving.map((m) => {
    const { velocity, gradient } = field.sample(m.position);
    if (held) {
      const far = held.sample(m.position);
      far.velocity.forEach((v, i) => (velocity[i] += v));
      far.gradient.forEach((g, j) => (gradient[j] += g));
    }
    const dp = m.position.map((_, k) => {
      let sum = 0;
      for (let i = 0; i < d; i++) sum -= m.momentum[i] * gradient[i * d + k];
      return sum;
    });
    return { position: Array.from(velocity), momentum: dp };
  });
}

const axpy = (x: readonly MovingState[], h: number, k: readonly MovingState[]): MovingState[] =>
  x.map((s, j) => ({
    position: s.position.map((v, i) => v + h * k[j].position[i]),
    momentum: s.momentum.map((v, i) => v + h * k[j].momentum[i]),
  }));

export class ScatterMotion {
  private state: MovingState[];
  private clock = 0;
  private readonly held: JetField | null;

  /** `held`: particles that stay still (the design) around the moving ones. */
  constructor(
    start: readonly MovingState[],
    private readonly sigma: number,
    private readonly scenery: MotionScenery,
    held: readonly FieldParticle[] = [],
    private readonly maxStep = 1 / 120,
  ) {
    if (!(sigma > 0)) throw new RangeError(`sigma must be > 0, got ${sigma}`);
    const { dim, a } = scenery;
    this.held = held.length > 0 ? new JetField(held, { dim, a }) : null;
    this.state = start.map((s) => ({ position: [...s.position], momentum: [...s.momentum] }));
  }

  /** The moving particles now (copies). */
  get states(): MovingState[] {
    return this.state.map((s) => ({ position: [...s.position], momentum: [...s.momentum] }));
  }

  /** Seconds advanced so far. */
  get time(): number {
    return this.clock;
  }

  /** Advance to `time` (no earlier than now), the driven particles given at any time between. */
  advanceTo(time: number, driven: Surroundings): void {
    const span = time - this.clock;
    if (!(span > 0) || this.state.length === 0) {
      this.clock = Math.max(this.clock, time);
      return;
    }
    const steps = Math.ceil(span / this.maxStep);
    const h = span / steps;
    const rates = (x: readonly MovingState[], t: number) =>
      scatterRates(x, driven(t), this.sigma, this.scenery, this.held);
    for (let k = 0; k < steps; k++) {
      const t = this.clock + k * h;
      const x = this.state;
      const k1 = rates(x, t);
      const k2 = rates(axpy(x, h / 2, k1), t + h / 2);
      const k3 = rates(axpy(x, h / 2, k2), t + h / 2);
      const k4 = rates(axpy(x, h, k3), t + h);
      const next = x.map((s, j) => {
        const mix = (key: 'position' | 'momentum') =>
          s[key].map((v, i) => v + (h / 6) *
            (k1[j][key][i] + 2 * k2[j][key][i] + 2 * k3[j][key][i] + k4[j][key][i]));
        return { position: mix('position'), momentum: mix('momentum') };
      });  // prettier-ignore
      if (!next.every((s) => [...s.position, ...s.momentum].every(Number.isFinite)))
        throw new RangeError(
          `the scattered particles' motion blew up at t = ${(t + h).toFixed(3)} s: ` +
            'scatter fewer particles, a larger radius or a smaller sigma',
        );
      this.state = next;
    }
    this.clock = time;
  }
}
