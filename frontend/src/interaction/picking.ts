/** Screen-space picking (pure): nearest point to the pointer, points inside a drag box. */

export interface ScreenPoint {
  readonly x: number;
  readonly y: number;
}

export interface ScreenRect {
  readonly left: number;
  readonly top: number;
  readonly right: number;
  readonly bottom: number;
}

/**
 * Index of the point nearest to `at` within `radius` pixels, or -1. Ties go to the later point
 * (drawn on top).
 */
export function nearestWithin(
  points: readonly ScreenPoint[],
  at: ScreenPoint,
  radius: number,
): number {
  if (!(radius >= 0)) throw new RangeError(`radius must be >= 0, got ${radius}`);
  let best = -1;
  let bestDistance = Infinity;
  points.forEach((p, i) => {
    const d = Math.hypot(p.x - at.x, p.y - at.y);
    if (d <= radius && d <= bestDistance) {
      best = i;
      bestDistance = d;
    }
  });
  return best;
}

/** The rectangle spanned by two corners (any order). */
export function rectFromCorners(a: ScreenPoint, b: ScreenPoint): ScreenRect {
  return {
    left: Math.min(a.x, b.x),
    right: Math.max(a.x, b.x),
    top: Math.min(a.y, b.y),
    bottom: Math.max(a.y, b.y),
  };
}

/** Indices of the points inside `rect` (edges included). */
export function indicesInRect(points: readonly ScreenPoint[], rect: ScreenRect): number[] {
  const out: number[] = [];
  points.forEach((p, i) => {
    if (p.x >= rect.left && p.x <= rect.right && p.y >= rect.top && p.y <= rect.bottom) out.push(i);
  });
  return out;
}
