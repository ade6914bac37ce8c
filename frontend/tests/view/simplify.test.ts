import { describe, expect, it } from 'vitest';
import { MAX_RUN, simplifyPolyline } from '../../src/view/simplify';

type Point = readonly number[];

const helix = (n: number): Point[] =>
  Array.from({ length: n }, (_, k) => {
    const t = (6 * Math.PI * k) / (n - 1);
    return [Math.cos(t), 0.2 * t, Math.sin(t)];
  });

function distanceToSegment(p: Point, a: Point, b: Point): number {
  const d = [0, 1, 2].map((i) => (b[i] ?? 0) - (a[i] ?? 0));
  const q = [0, 1, 2].map((i) => (p[i] ?? 0) - (a[i] ?? 0));
  const len2 = d[0] ** 2 + d[1] ** 2 + d[2] ** 2;
  const t =
    len2 > 0 ? Math.min(1, Math.max(0, (q[0] * d[0] + q[1] * d[1] + q[2] * d[2]) / len2)) : 0;
  return Math.hypot(q[0] - t * d[0], q[1] - t * d[1], q[2] - t * d[2]);
}

/** The largest distance and speed error of a dropped vertex from the kept segment around it. */
function worstErrors(
  points: Point[],
  speeds: number[],
  keep: Uint8Array,
): { distance: number; speed: number } {
  let distance = 0;
  let speed = 0;
  let from = 0;
  for (let k = 1; k < points.length; k++) {
    if (!keep[k]) continue;
    for (let i = from + 1; i < k; i++) {
      distance = Math.max(distance, distanceToSegment(points[i], points[from], points[k]));
      // speed against the interpolation at the projection, as the simplifier measures it
      const a = points[from];
      const b = points[k];
      const d = [0, 1, 2].map((j) => (b[j] ?? 0) - (a[j] ?? 0));
      const q = [0, 1, 2].map((j) => (points[i][j] ?? 0) - (a[j] ?? 0));
      const len2 = d[0] ** 2 + d[1] ** 2 + d[2] ** 2;
      const t =
        len2 > 0 ? Math.min(1, Math.max(0, (q[0] * d[0] + q[1] * d[1] + q[2] * d[2]) / len2)) : 0;
      speed = Math.max(
        speed,
        Math.abs(speeds[i] - (speeds[from] + t * (speeds[k] - speeds[from]))),
      );
    }
    from = k;
  }
  return { distance, speed };
}

describe('simplifyPolyline', () => {
  it('keeps the two ends of a straight line only, and a vertex every MAX_RUN on a long one', () => {
    const points = Array.from({ length: 50 }, (_, k) => [k / 49, 2 * (k / 49)]);
    const keep = new Uint8Array(50);
    expect(
      simplifyPolyline(
        points,
        points.map(() => 1),
        1e-9,
        1e-9,
        keep,
      ),
    ).toBe(2);
    expect(keep[0]).toBe(1);
    expect(keep[49]).toBe(1);
    expect(keep.reduce((a, b) => a + b, 0)).toBe(2);
    const long = Array.from({ length: 4 * MAX_RUN + 1 }, (_, k) => [k, 0, 0]);
    const marks = new Uint8Array(long.length);
    expect(
      simplifyPolyline(
        long,
        long.map(() => 1),
        1e-9,
        1e-9,
        marks,
      ),
    ).toBe(5);
    expect([0, MAX_RUN, 2 * MAX_RUN, 3 * MAX_RUN, 4 * MAX_RUN].every((k) => marks[k] === 1)).toBe(
      true,
    );
  });

  it('keeps every dropped vertex of a 3D helix within the tolerance, and fewer vertices for a ' +
      'larger one', () => {
    const points = helix(2000);
    const speeds = points.map((p) => 1 + 0.5 * p[0]);
    const counts: number[] = [];
    for (const tolerance of [1e-4, 1e-3, 1e-2]) {
      const keep = new Uint8Array(points.length);
      const kept = simplifyPolyline(points, speeds, tolerance, 1, keep);
      expect(kept).toBe(keep.reduce((a, b) => a + b, 0));
      expect(keep[0] && keep[points.length - 1]).toBe(1);
      const { distance } = worstErrors(points, speeds, keep);
      expect(distance).toBeLessThanOrEqual(tolerance * (1 + 1e-9));
      counts.push(kept);
    }
    expect(counts[0]).toBeGreaterThan(counts[1]);
    expect(counts[1]).toBeGreaterThan(counts[2]);
    // sagitta of a chord of the unit circle: s = c^2 / 8, so at 1e-2 a chord spans ~0.28 rad
    expect(counts[2]).toBeLessThan(points.length / 10);
  });

  it('keeps the vertices where the speed changes faster than its tolerance, even on a straight ' +
      'line', () => {
    const points = Array.from({ length: 101 }, (_, k) => [k / 100, 0]);
    const speeds = points.map((_, k) => (k === 60 ? 2 : 1));
    const keep = new Uint8Array(points.length);
    simplifyPolyline(points, speeds, 1e-3, 0.05, keep);
    expect(keep[60]).toBe(1);
    expect(worstErrors(points, speeds, keep).speed).toBeLessThanOrEqual(0.05);
    // a bump below the speed tolerance is not worth a vertex
    const small = points.map((_, k) => (k === 60 ? 1.01 : 1));
    simplifyPolyline(points, small, 1e-3, 0.05, keep);
    expect(keep[60]).toBe(0);
    expect(worstErrors(points, small, keep).speed).toBeLessThanOrEqual(0.05);
  });

  it('a vertex with a NaN coordinate or speed is kept, not hidden in a segment', () => {
    const points = Array.from({ length: 11 }, (_, k) => [k, 0]);
    points[4] = [Number.NaN, 0];
    const speeds = points.map((_, k) => (k === 7 ? Number.NaN : 1));
    const keep = new Uint8Array(points.length);
    simplifyPolyline(points, speeds, 0.1, 0.1, keep);
    expect(keep[4]).toBe(1);
    expect(keep[7]).toBe(1);
  });

  it('tolerance 0 keeps every vertex of a curve; 1 or 2 points are kept as they are', () => {
    const points = helix(100);
    const keep = new Uint8Array(points.length);
    expect(
      simplifyPolyline(
        points,
        points.map(() => 1),
        0,
        0,
        keep,
      ),
    ).toBe(100);
    expect(simplifyPolyline([[0, 0]], [1], 1, 1, keep)).toBe(1);
    expect(
      simplifyPolyline(
        [
          [0, 0],
          [1, 1],
        ],
        [1, 2],
        1,
        1,
        keep,
      ),
    ).toBe(2);
    expect(simplifyPolyline([], [], 1, 1, keep)).toBe(0);
  });

  it('a closed loop keeps its start and end (the closure does not open)', () => {
    const n = 200;
    const points = Array.from({ length: n + 1 }, (_, k) => [
      Math.cos((2 * Math.PI * k) / n),
      Math.sin((2 * Math.PI * k) / n),
    ]);
    const keep = new Uint8Array(points.length);
    const kept = simplifyPolyline(
      points,
      points.map(() => 1),
      1e-2,
      1,
      keep,
    );
    expect(keep[0]).toBe(1);
    expect(keep[n]).toBe(1);
    expect(kept).toBeGreaterThan(3);
    expect(
      worstErrors(
        points,
        points.map(() => 1),
        keep,
      ).distance,
    ).toBeLessThanOrEqual(1e-2);
  });
});
