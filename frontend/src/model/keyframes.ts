/**
 * The scene's timeline (`timeline` in shared/schema/scene.schema.json): particle states keyed at
 * times, matched by id, interpolated between keys linearly or by cubic Bezier segments with
 * Catmull-Rom tangents, exactly as backend/jetsolve/timeline/keyframes.py does, so the editor's
 * scrubbing and the exports agree. Plain data in, plain data out: no DOM.
 */
import type { JetfieldScene } from './generated/scene';

export type Interpolation = 'linear' | 'bezier';

export interface KeyedState {
  readonly id: string;
  readonly position: readonly number[];
  readonly momentum: readonly number[];
  readonly mu?: readonly (readonly number[])[];
  readonly sigma: number;
}

export interface Key {
  readonly time: number;
  readonly particles: readonly KeyedState[];
}

export interface TimelineDoc {
  readonly interpolation?: Interpolation;
  readonly loop?: boolean;
  readonly keys: readonly Key[];
}

/** A state at one time: id, position, momentum, mu (d x d, zeros for a 0-jet), sigma. */
export interface Interpolated {
  readonly id: string;
  readonly position: number[];
  readonly momentum: number[];
  readonly mu: number[][];
  readonly sigma: number;
}

type Vec = number[];

const zeros = (d: number): number[][] =>
  Array.from({ length: d }, () => new Array<number>(d).fill(0));

/** The scene's timeline, or null (a scene without keys is still). */
export function timelineOf(scene: JetfieldScene): TimelineDoc | null {
  const t = (scene as { timeline?: TimelineDoc }).timeline;
  return t && t.keys.length > 0 ? t : null;
}

/** The keys sorted by time. */
export function sortedKeys(timeline: TimelineDoc): Key[] {
  return [...timeline.keys].sort((a, b) => a.time - b.time);
}

/** `t` brought back into [start, end] when the timeline loops (as the Python Timeline.wrapped). */
export function wrapTime(timeline: TimelineDoc, t: number): number {
  const keys = sortedKeys(timeline);
  const start = keys[0].time;
  const end = keys[keys.length - 1].time;
  const span = end - start;
  if (!timeline.loop || span <= 0 || (t >= start && t <= end)) return t;
  const r = (t - start) % span;
  return start + (r < 0 ? r + span : r);
}

function flat(state: KeyedState, d: number): Vec {
  const mu = state.mu ?? zeros(d);
  return [...state.position, ...state.momentum, ...mu.flat(), state.sigma];
}

function unflat(id: string, v: Vec, d: number): Interpolated {
  const mu: number[][] = [];
  for (let r = 0; r < d; r++) mu.push(v.slice(2 * d + r * d, 2 * d + (r + 1) * d));
  return {
    id,
    position: v.slice(0, d),
    momentum: v.slice(d, 2 * d),
    mu,
    sigma: v[2 * d + d * d],
  };
}

const lerp = (a: Vec, b: Vec, s: number) => a.map((x, i) => (1 - s) * x + s * b[i]);

function bezier(p0: Vec, p1: Vec, p2: Vec, p3: Vec, s: number): Vec {
  const u = 1 - s;
  return p0.map(
    (_, i) => u * u * u * p0[i] + 3 * u * u * s * p1[i] + 3 * u * s * s * p2[i] + s * s * s * p3[i],
  );
}

/** Every keyed particle's state at time `t` (held at the first / last key, or wrapped). */
export function statesAt(timeline: TimelineDoc, t: number): Interpolated[] {
  const keys = sortedKeys(timeline);
  const ids = keys[0].particles.map((p) => p.id);
  const d = keys[0].particles[0].position.length;
  const time = wrapTime(timeline, t);
  const times = keys.map((k) => k.time);
  const values = keys.map((k) => {
    const byId = new Map(k.particles.map((p) => [p.id, p]));
    return ids.map((id) => {
      const state = byId.get(id);
      if (!state) throw new RangeError(`the key at t = ${k.time} has no state for ${id}`);
      return flat(state, d);
    });
  });
  const last = keys.length - 1;
  if (keys.length === 1 || time <= times[0]) return ids.map((id, j) => unflat(id, values[0][j], d));
  if (time >= times[last]) return ids.map((id, j) => unflat(id, values[last][j], d));
  let k = 0;
  while (k + 1 < last && times[k + 1] <= time) k++;
  const [t0, t1] = [times[k], times[k + 1]];
  const s = (time - t0) / (t1 - t0);
  return ids.map((id, j) => {
    const a = values[k][j];
    const b = values[k + 1][j];
    if ((timeline.interpolation ?? 'bezier') === 'linear') return unflat(id, lerp(a, b, s), d);
    const before = k > 0 ? values[k - 1][j] : a;
    const after = k + 2 <= last ? values[k + 2][j] : b;
    const tb = k > 0 ? times[k - 1] : t0;
    const ta = k + 2 <= last ? times[k + 2] : t1;
    const h = (t1 - t0) / 3;
    const c1 = a.map((x, i) => x + (h * (b[i] - before[i])) / (t1 - tb));
    const c2 = b.map((x, i) => x - (h * (after[i] - a[i])) / (ta - t0));
    return unflat(id, bezier(a, c1, c2, b, s), d);
  });
}

/** The scene with `states` keyed at `time` (a key already at that time is replaced). */
export function withKey(scene: JetfieldScene, time: number, states: readonly KeyedState[]) {
  const old = timelineOf(scene);
  const keys = (old?.keys ?? []).filter((k) => k.time !== time);
  const timeline: TimelineDoc = {
    interpolation: old?.interpolation ?? 'bezier',
    loop: old?.loop ?? false,
    keys: [...keys, { time, particles: states }].sort((a, b) => a.time - b.time),
  };
  return { ...scene, timeline } as JetfieldScene;
}

/** The scene with the timeline's interpolation or loop changed (no timeline: unchanged). */
export function withTimelineOptions(
  scene: JetfieldScene,
  options: { interpolation?: Interpolation; loop?: boolean },
): JetfieldScene {
  const old = timelineOf(scene);
  if (!old) return scene;
  return { ...scene, timeline: { ...old, ...options } } as JetfieldScene;
}

/** The scene without the key at `time` (no keys left: no timeline). */
export function withoutKey(scene: JetfieldScene, time: number): JetfieldScene {
  const old = timelineOf(scene);
  if (!old) return scene;
  const keys = old.keys.filter((k) => k.time !== time);
  const next: Record<string, unknown> = { ...scene };
  if (keys.length === 0) delete next.timeline;
  else next.timeline = { ...old, keys };
  return next as unknown as JetfieldScene;
}

/** Keyed states of solved particles ({position, sigma, momentum, mu}), ids p0, p1, ... */
export function statesOfParticles(
  particles: readonly {
    position: readonly number[];
    sigma: number;
    momentum?: readonly number[];
    mu?: readonly (readonly number[])[] | null;
  }[],
): KeyedState[] {
  return particles.map((p, i) => ({
    id: `p${i}`,
    position: [...p.position],
    momentum: [...(p.momentum ?? p.position.map(() => 0))],
    ...(p.mu ? { mu: p.mu.map((row) => [...row]) } : {}),
    sigma: p.sigma,
  }));
}
