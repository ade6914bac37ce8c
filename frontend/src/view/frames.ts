/**
 * Local frames (T, N, B) along an ordered run of particle positions, estimated from the points
 * themselves (pure). Frenet: N follows the turning of T; Bishop: N is transported along the run
 * with the least rotation. For drawing the frames of a generator on demand.
 */
import type { Element, Particle } from '../model/document';

export type V3 = [number, number, number];

export interface Frame {
  readonly origin: V3;
  readonly t: V3;
  readonly n: V3;
  readonly b: V3;
}

const sub = (a: V3, b: V3): V3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a: V3, b: V3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: V3, b: V3): V3 => [
  a[1] * b[2] - a[2] * b[1],
  a[2] * b[0] - a[0] * b[2],
  a[0] * b[1] - a[1] * b[0],
];
const scale = (a: V3, s: number): V3 => [a[0] * s, a[1] * s, a[2] * s];
const norm = (a: V3) => Math.hypot(...a);
const unit = (a: V3): V3 | null => (norm(a) > 1e-12 ? scale(a, 1 / norm(a)) : null);

/**
 * A unit vector perpendicular to unit `t` (projected `hint`, else an axis least aligned with t).
 */
function perpendicular(t: V3, hint: V3 | null): V3 {
  for (const c of [hint, [0, 0, 1] as V3, [0, 1, 0] as V3, [1, 0, 0] as V3]) {
    if (!c) continue;
    const p = unit(sub(c, scale(t, dot(c, t))));
    if (p) return p;
  }
  return [1, 0, 0];
}

/** Frames at each of `points` (at least 2, distinct neighbours); `closed` wraps the ends. */
export function discreteFrames(
  points: readonly V3[],
  kind: 'frenet' | 'bishop',
  closed = false,
): Frame[] {
  const n = points.length;
  if (n < 2) throw new RangeError(`points must have at least 2 entries, got ${n}`);
  const at = (i: number) => points[closed ? (i + n) % n : Math.min(n - 1, Math.max(0, i))];
  const ts = points.map((_, i) => unit(sub(at(i + 1), at(i - 1))) ?? ([1, 0, 0] as V3));
  const frames: Frame[] = [];
  let previous: V3 | null = null;
  for (let i = 0; i < n; i++) {
    const t = ts[i];
    const turn = unit(
      sub(
        ts[closed ? (i + 1) % n : Math.min(n - 1, i + 1)],
        ts[closed ? (i - 1 + n) % n : Math.max(0, i - 1)],
      ),
    );
    const normal: V3 =
      kind === 'frenet' || previous === null
        ? perpendicular(t, turn ?? previous)
        : perpendicular(t, previous);
    previous = normal;
    frames.push({ origin: [...points[i]] as V3, t, n: normal, b: cross(t, normal) });
  }
  return frames;
}

/** Frames to draw, each with the length of its axes. */
export interface FrameSet {
  readonly frames: Frame[];
  readonly lengths: number[];
}

/**
 * The frames of the generated particles of each curve, circle and helix (estimated from their
 * positions, with the element's frame kind), axes 0.6 sigma long; an element with fewer than two
 * generated particles has none.
 */
export function generatorFrames(
  elements: readonly Element[],
  generated: readonly Particle[],
): FrameSet {
  const frames: Frame[] = [];
  const lengths: number[] = [];
  for (const e of elements) {
    if (e.type !== 'curve' && e.type !== 'circle' && e.type !== 'helix') continue;
    const own = generated.filter((p) => p.element === e.id);
    if (own.length < 2) continue;
    const points = own.map((p) => [p.position[0], p.position[1], p.position[2] ?? 0] as V3);
    const closed = e.type === 'circle' || (e.type === 'curve' && e.closed === true);
    discreteFrames(points, e.frame ?? 'frenet', closed).forEach((f, k) => {
      frames.push(f);
      lengths.push(0.6 * own[k].sigma);
    });
  }
  return { frames, lengths };
}
