/**
 * A brush stroke as keyframes (thesis 4.3, 4.7): a particle constrained to the stroke, its
 * momentum blended toward the stroke's velocity after each step, p_k = (1 - b) p_(k-1) + b v_k
 * (b = 1: the stroke's velocity itself; small b: a momentum that lags and smooths the stroke).
 * The stroke is resampled every `keyEvery` seconds of its own timing; each sample becomes a key
 * holding the brush particle and the other particles as designed (held still), so every key has
 * the same ids.
 */
import type { KeyedState, TimelineDoc } from './keyframes';

export interface StrokeSample {
  /** Seconds since the stroke began. */
  readonly t: number;
  readonly position: readonly number[];
}

export interface BrushOptions {
  /** Pull of the momentum toward the stroke's velocity, in [0, 1]. */
  readonly blend: number;
  readonly sigma: number;
  /** Seconds between keys (default 0.1). */
  readonly keyEvery?: number;
  /** Time of the first key (default 0). */
  readonly start?: number;
  /** Id of the brush particle (default "brush"). */
  readonly id?: string;
}

/** The stroke's position at time t (linear between samples, held at the ends). */
function positionAt(samples: readonly StrokeSample[], t: number): number[] {
  if (t <= samples[0].t) return [...samples[0].position];
  const last = samples[samples.length - 1];
  if (t >= last.t) return [...last.position];
  let k = 0;
  while (samples[k + 1].t < t) k++;
  const [a, b] = [samples[k], samples[k + 1]];
  const s = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1;
  return a.position.map((x, i) => (1 - s) * x + s * b.position[i]);
}

/** The keyframes of a stroke (at least two samples over a positive time), with `others` still. */
export function strokeTimeline(
  samples: readonly StrokeSample[],
  others: readonly KeyedState[],
  options: BrushOptions,
): TimelineDoc {
  const { blend, sigma } = options;
  if (!(blend >= 0 && blend <= 1)) throw new RangeError(`b must be in [0, 1], got ${blend}`);
  if (!(sigma > 0)) throw new RangeError(`sigma must be > 0, got ${sigma}`);
  const span = samples.length > 1 ? samples[samples.length - 1].t - samples[0].t : 0;
  if (!(span > 0)) throw new RangeError('a stroke needs two samples over some time: drag longer');
  const every = options.keyEvery ?? 0.1;
  const count = Math.max(2, Math.round(span / every) + 1);
  const dt = span / (count - 1);
  const t0 = samples[0].t;
  const x = Array.from({ length: count }, (_, k) => positionAt(samples, t0 + k * dt));
  const velocity = (k: number) => {
    const [a, b] = [x[Math.max(0, k - 1)], x[Math.min(count - 1, k + 1)]];
    const h = (Math.min(count - 1, k + 1) - Math.max(0, k - 1)) * dt;
    return a.map((ai, i) => (b[i] - ai) / h);
  };
  const id = options.id ?? 'brush';
  const start = options.start ?? 0;
  let p = velocity(0).map((v) => blend * v);
  return {
    interpolation: 'bezier',
    loop: false,
    keys: x.map((position, k) => {
      if (k > 0) {
        const v = velocity(k);
        p = p.map((pi, i) => (1 - blend) * pi + blend * v[i]);
      }
      const brush: KeyedState = { id, position, momentum: [...p], sigma };
      return { time: start + k * dt, particles: [...others, brush] };
    }),
  };
}
