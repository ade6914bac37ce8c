/**
 * A brush stroke as keyframes with the brush's options (thesis 4.1-4.5): the stroke's keys of
 * model/brushStroke.ts (the brushed particle on the stroke, its momentum blended toward the
 * stroke's velocity), the brushed particle a 1-jet when asked, carrying the template's mu turned
 * with the stroke's direction at each key (model/brushJet.ts), and N scattered free 0-jets
 * (model/brushScatter.ts) that start at the brushed particle's first momentum and move by the
 * Hamiltonian dynamics (model/scatterMotion.ts) among the design and the brushed particle, which
 * goes linearly from key to key. Ids: the brush's (default "brush"), then "scatter0", ...
 */
import { type BrushParticle, brushMu } from './brushJet';
import { type ScatterOptions, scatterPositions } from './brushScatter';
import { type BrushOptions, type StrokeSample, strokeTimeline } from './brushStroke';
import type { FieldParticle } from './jetField';
import type { KeyedState, TimelineDoc } from './keyframes';
import { type MotionScenery, ScatterMotion } from './scatterMotion';

export interface BrushKeysOptions extends BrushOptions {
  readonly scenery: MotionScenery;
  /** Default: a 0-jet. */
  readonly particle?: BrushParticle;
  /** Default: none. */
  readonly scatter?: ScatterOptions;
}

export const scatterId = (j: number) => `scatter${j}`;

type Mat = number[][];

/** Each key's stroke direction (central differences), a pause keeping the one before. */
function keyDirections(positions: readonly (readonly number[])[]): number[][] {
  const n = positions.length;
  const raw = positions.map((_, k) => {
    const [a, b] = [positions[Math.max(0, k - 1)], positions[Math.min(n - 1, k + 1)]];
    return a.map((x, i) => b[i] - x);
  });
  const moving = (v: number[]) => Math.hypot(v[0], v[1]) > 0;
  let last = raw.find(moving) ?? [1, 0];
  return raw.map((v) => (moving(v) ? (last = v) : last));
}

const lerp = (a: readonly number[], b: readonly number[], s: number) =>
  a.map((x, i) => (1 - s) * x + s * b[i]);

/** The brushed particle between two of its keyed states. */
function between(a: KeyedState, b: KeyedState, s: number): FieldParticle {
  const mu = a.mu && b.mu ? a.mu.map((row, i) => lerp(row, b.mu![i], s)) : null;
  return {
    position: lerp(a.position, b.position, s),
    momentum: lerp(a.momentum, b.momentum, s),
    mu,
    sigma: a.sigma,
  };
}

/** The keyframes of a stroke with the brush's options (see the module comment). */
export function brushTimeline(
  samples: readonly StrokeSample[],
  others: readonly KeyedState[],
  options: BrushKeysOptions,
): TimelineDoc {
  const base = strokeTimeline(samples, others, options);
  const id = options.id ?? 'brush';
  const brushOf = (k: number) => base.keys[k].particles.find((p) => p.id === id)!;
  const muAt = brushMu(options.particle ?? { kind: '0-jet' }, options.sigma, options.scenery);
  const directions = keyDirections(base.keys.map((_, k) => brushOf(k).position));
  const brushed: KeyedState[] = base.keys.map((_, k) => {
    const state = brushOf(k);
    return muAt ? { ...state, mu: muAt(directions[k]) as Mat } : state;
  });
  const scatter = options.scatter;
  const count = scatter?.count ?? 0;
  const first = brushed[0];
  const motion =
    count > 0
      ? new ScatterMotion(
          scatterPositions(first.position, scatter!).map((position) => ({
            position,
            momentum: [...first.momentum],
          })),
          options.sigma,
          options.scenery,
          others,
        )
      : null;
  const t0 = base.keys[0].time;
  const keys = base.keys.map((key, k) => {
    if (motion && k > 0) {
      const [ta, tb] = [base.keys[k - 1].time - t0, key.time - t0];
      motion.advanceTo(tb, (t) => [
        between(brushed[k - 1], brushed[k], Math.min(1, Math.max(0, (t - ta) / (tb - ta)))),
      ]);
    }
    const scattered: KeyedState[] = (motion?.states ?? []).map((s, j) => ({
      id: scatterId(j),
      position: s.position,
      momentum: s.momentum,
      sigma: options.sigma,
    }));
    return { time: key.time, particles: [...others, brushed[k], ...scattered] };
  });
  return { ...base, keys };
}
