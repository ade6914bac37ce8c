/**
 * Drags stay inside the scene box: a dragged point, or a dragged group as a whole (its offsets
 * kept), stops at the box's faces instead of leaving the view. Pure.
 */

export interface Box {
  readonly min: readonly number[];
  readonly max: readonly number[];
}

/** `point` moved onto the box where it is outside it (each axis on its own). */
export function clampPoint(point: readonly number[], box: Box): number[] {
  return point.map((x, i) => Math.min(box.max[i] ?? x, Math.max(box.min[i] ?? x, x)));
}

/**
 * `offset` shortened per axis so that every one of `from` (the points at the drag's start) moved
 * by it stays inside the box; a point already outside the box is not pushed further out.
 */
export function clampOffset(
  from: readonly (readonly number[])[],
  offset: readonly number[],
  box: Box,
): number[] {
  return offset.map((d, i) => {
    let lo = -Infinity;
    let hi = Infinity;
    for (const p of from) {
      const min = box.min[i];
      const max = box.max[i];
      if (min === undefined || max === undefined) continue;
      lo = Math.max(lo, Math.min(0, min - p[i]));
      hi = Math.min(hi, Math.max(0, max - p[i]));
    }
    return Math.min(hi, Math.max(lo, d));
  });
}

/** Whether clamping changed anything (the drag met the box). */
export function clamped(a: readonly number[], b: readonly number[]): boolean {
  return a.some((x, i) => Math.abs(x - b[i]) > 1e-12 * (1 + Math.abs(x)));
}

/** What the user is told once per drag that met the box. */
export const CLAMP_HINT =
  'Kept inside the box: make the box larger (scene panel, Bounds) to go further.';
