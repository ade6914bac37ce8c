/**
 * Polyline simplification for drawing, with the speed as a second error: the vertices of a
 * streamline that can be left out so the drawn line stays within `tolerance` (world units) of
 * every received vertex and its colour (speed, linearly interpolated along the kept segment)
 * within `speedTolerance`. The view uses it while a gesture draws at the interactive resolution:
 * on a CPU rasteriser the lines' cost follows their segment count more than their pixels
 * (README, "Dragging in the editor"), and the streamlines' steps are a few pixels long.
 *
 * Greedy: from each kept vertex the segment is stretched over as many following vertices as stay
 * within the tolerances, at most MAX_RUN. On the tornado preset's 33 155 vertices (tolerance
 * 2^-7, 1 % of the top speed; Node 20, best of 30, 2026-12-21) it took 1.0 ms against 6.5 ms for
 * Douglas-Peucker and kept fewer vertices (12 454 against 14 809); a drag re-simplifies every
 * revision's lines on the main thread.
 */

/**
 * Longest stretch a segment may replace: bounds the work per vertex (each stretch is re-checked
 * whole).
 */
export const MAX_RUN = 64;

/**
 * Marks with 1 in `keep` (length >= points.length; its first points.length entries are
 * overwritten) the vertices a simplified copy of the polyline keeps; returns how many. The first
 * and last vertex are always kept, so a line's ends and its closure do not move.
 */
export function simplifyPolyline(
  points: readonly (readonly number[])[],
  speeds: readonly number[],
  tolerance: number,
  speedTolerance: number,
  keep: Uint8Array,
): number {
  const n = points.length;
  keep.fill(0, 0, n);
  if (n <= 2) {
    keep.fill(1, 0, n);
    return n;
  }
  const tol2 = tolerance * tolerance;
  keep[0] = 1;
  let kept = 1;
  let from = 0;
  let to = 2;
  while (to < n) {
    if (to - from <= MAX_RUN && withinTolerances(points, speeds, from, to, tol2, speedTolerance)) {
      to += 1;
    } else {
      // the segment from `from` to `to - 1` was within them: keep its end, start the next there
      from = to - 1;
      keep[from] = 1;
      kept += 1;
      to = from + 2;
    }
  }
  keep[n - 1] = 1;
  return kept + 1;
}

/**
 * Whether every vertex strictly between `a` and `b` is within the tolerances of the segment a-b.
 */
function withinTolerances(
  points: readonly (readonly number[])[],
  speeds: readonly number[],
  a: number,
  b: number,
  tol2: number,
  speedTolerance: number,
): boolean {
  const pa = points[a];
  const pb = points[b];
  const ax = pa[0];
  const ay = pa[1];
  const az = pa[2] ?? 0;
  const dx = pb[0] - ax;
  const dy = pb[1] - ay;
  const dz = (pb[2] ?? 0) - az;
  const len2 = dx * dx + dy * dy + dz * dz;
  const sa = speeds[a];
  const ds = speeds[b] - sa;
  for (let i = a + 1; i < b; i++) {
    const p = points[i];
    const qx = p[0] - ax;
    const qy = p[1] - ay;
    const qz = (p[2] ?? 0) - az;
    const along = len2 > 0 ? (qx * dx + qy * dy + qz * dz) / len2 : 0;
    const t = along < 0 ? 0 : along > 1 ? 1 : along;
    const ex = qx - t * dx;
    const ey = qy - t * dy;
    const ez = qz - t * dz;
    // written so a NaN fails the test: the vertex is kept
    if (!(ex * ex + ey * ey + ez * ez <= tol2)) return false;
    if (!(Math.abs(speeds[i] - (sa + t * ds)) <= speedTolerance)) return false;
  }
  return true;
}
