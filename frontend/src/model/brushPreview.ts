/**
 * What a brush stroke moves while it is drawn: the brushed particle at the latest sample, its
 * momentum blended toward the velocity of the last segment, p <- (1 - b) p + b dx/dt (a 1-jet
 * carrying the template's mu turned with that segment), and the scattered 0-jets moving by the
 * dynamics of model/scatterMotion.ts from sample to sample, the brushed particle going linearly
 * between them. The scatter is placed at the first sample and starts moving at the second, with
 * the brushed particle's momentum then (before it the stroke has no velocity). The keys written
 * at the end are model/brushKeys.ts's, from the stroke resampled at even times.
 */
import { type BrushParticle, brushMu } from './brushJet';
import { type ScatterOptions, scatterPositions } from './brushScatter';
import type { StrokeSample } from './brushStroke';
import type { FieldParticle } from './jetField';
import { type MotionScenery, ScatterMotion } from './scatterMotion';

export interface PreviewOptions {
  readonly blend: number;
  readonly sigma: number;
  readonly scenery: MotionScenery;
  readonly particle?: BrushParticle;
  readonly scatter?: ScatterOptions;
}

type Mat = number[][];

export class StrokePreview {
  private brush: FieldParticle;
  private last: StrokeSample;
  private direction: number[];
  private readonly spots: number[][];
  private motion: ScatterMotion | null = null;
  private readonly muAt: ((direction: readonly number[]) => Mat) | null;

  constructor(
    first: StrokeSample,
    private readonly designed: readonly FieldParticle[],
    private readonly options: PreviewOptions,
  ) {
    this.muAt = brushMu(options.particle ?? { kind: '0-jet' }, options.sigma, options.scenery);
    this.last = first;
    this.direction = [1, 0];
    this.brush = this.brushState(first.position, first.position.map(() => 0));
    const scatter = options.scatter;
    this.spots = scatter && scatter.count > 0 ? scatterPositions(first.position, scatter) : [];
  }

  /** The stroke's next sample: the brushed particle moves there, the scatter follows. */
  add(sample: StrokeSample): void {
    const dt = sample.t - this.last.t;
    if (!(dt > 0)) return;
    const step = sample.position.map((x, i) => x - this.last.position[i]);
    if (Math.hypot(step[0], step[1]) > 0) this.direction = step;
    const b = Math.min(1, Math.max(0, this.options.blend));
    const before = this.brush;
    const momentum = before.momentum!.map((p, i) => (1 - b) * p + (b * step[i]) / dt);
    this.brush = this.brushState(sample.position, momentum);
    if (!this.motion && this.spots.length > 0)
      this.motion = new ScatterMotion(
        this.spots.map((position) => ({ position, momentum: [...momentum] })),
        this.options.sigma,
        this.options.scenery,
        this.designed,
      );
    else if (this.motion) {
      const [t0, after] = [this.motion.time, this.brush];
      const s = (t: number) => Math.min(1, Math.max(0, (t - t0) / dt));
      this.motion.advanceTo(t0 + dt, (t) => [mix(before, after, s(t))]);
    }
    this.last = sample;
  }

  /** The brushed particle now. */
  get brushed(): FieldParticle {
    return this.brush;
  }

  /** The scattered particles now (size sigma, 0-jets). */
  get scattered(): FieldParticle[] {
    const sigma = this.options.sigma;
    if (!this.motion) return this.spots.map((position) => ({
      position, momentum: position.map(() => 0), sigma }));  // prettier-ignore
    return this.motion.states.map((s) => ({ ...s, sigma }));
  }

  /** Every particle of the field now: the design, the brushed particle and the scatter. */
  particles(): FieldParticle[] {
    return [...this.designed, this.brush, ...this.scattered];
  }

  private brushState(position: readonly number[], momentum: number[]): FieldParticle {
    const mu = this.muAt ? this.muAt(this.direction) : null;
    return { position: [...position], momentum, mu, sigma: this.options.sigma };
  }
}

function mix(a: FieldParticle, b: FieldParticle, s: number): FieldParticle {
  const lerp = (x: readonly number[], y: readonly number[]) =>
    x.map((v, i) => (1 - s) * v + s * y[i]);
  return {
    position: lerp(a.position, b.position),
    momentum: lerp(a.momentum!, b.momentum!),
    mu: a.mu && b.mu ? a.mu.map((row, i) => lerp(row, b.mu![i])) : null,
    sigma: a.sigma,
  };
}
