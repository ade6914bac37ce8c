/**
 * Polyline simplification for drawing (Douglas-Peucker, with the speed as a second error): the
 * vertices of a streamline that can be left out so the drawn line stays within `tolerance` (world
 * units) of every received vertex and its colour (speed, linearly interpolated along the kept
 * segment) within `speedTolerance`. The view uses it while a gesture draws at the interactive
 * resolution: on a CPU rasteriser the lines' cost follows their segment count, not their pixels
 * (bench/bench_drag.mjs), and the streamlines' steps are a few pixels long.
 */

/** Reused between calls: the explicit stack of [first, last] index pairs still to split. */
let stack = new Int32Array(64);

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
  keep[0] = 1;
  keep[n - 1] = 1;
  let kept = 2;
  const tol2 = tolerance * tolerance;
  let top = 0;
  const push = (a: number, b: number) => {
    if (top + 2 > stack.length) {
      const grown = new Int32Array(2 * stack.length);
      grown.set(stack);
      stack = grown;
    }
    stack[top++] = a;
    stack[top++] = b;
  };
  push(0, n - 1);
  while (top > 0) {
    const b = stack[--top];
    const a = stack[--top];
    if (b - a < 2) continue;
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
    // the vertex that breaks the tolerances most, as a ratio to them (> 1: must be kept)
    let worst = -1;
    let worstRatio = 1;
    for (let i = a + 1; i < b; i++) {
      const p = points[i];
      const qx = p[0] - ax;
      const qy = p[1] - ay;
      const qz = (p[2] ?? 0) - az;
      const t = len2 > 0 ? Math.min(1, Math.max(0, (qx * dx + qy * dy + qz * dz) / len2)) : 0;
      const ex = qx - t * dx;
      const ey = qy - t * dy;
      const ez = qz - t * dz;
      const distanceRatio = tol2 > 0 ? (ex * ex + ey * ey + ez * ez) / tol2 : Infinity;
      const speedError = Math.abs(speeds[i] - (sa + t * ds));
      const speedRatio = speedTolerance > 0 ? speedError / speedTolerance : speedError > 0 ? Infinity : 0;
      // distanceRatio is squared; compare like with like
      const ratio = Math.max(distanceRatio, speedRatio * speedRatio);
      if (ratio > worstRatio) {
        worstRatio = ratio;
        worst = i;
      }
    }
    if (worst < 0) continue;
    keep[worst] = 1;
    kept += 1;
    push(a, worst);
    push(worst, b);
  }
  return kept;
}
