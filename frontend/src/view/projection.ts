/** Pure 2D view maths (no three.js, no DOM): fitting the orthographic frustum, picking. */

export interface Frustum {
  left: number;
  right: number;
  bottom: number;
  top: number;
}

export interface Rect {
  left: number;
  top: number;
  width: number;
  height: number;
}

/**
 * The smallest frustum with the viewport's aspect (width / height) that shows the box
 * [min, max] (first two coordinates) centred, grown by `margin` (a fraction) on each side.
 */
export function fitFrustum(
  min: readonly number[],
  max: readonly number[],
  aspect: number,
  margin = 0.05,
): Frustum {
  if (!(aspect > 0) || !Number.isFinite(aspect))
    throw new RangeError(`aspect must be > 0, got ${aspect}`);
  const cx = (min[0] + max[0]) / 2;
  const cy = (min[1] + max[1]) / 2;
  let halfW = ((max[0] - min[0]) / 2) * (1 + margin);
  let halfH = ((max[1] - min[1]) / 2) * (1 + margin);
  if (halfW / halfH > aspect) halfH = halfW / aspect;
  else halfW = halfH * aspect;
  return { left: cx - halfW, right: cx + halfW, bottom: cy - halfH, top: cy + halfH };
}

/** World (x, y) under the client-space point (clientX, clientY) of an element at `rect`. */
export function clientToWorld(
  clientX: number,
  clientY: number,
  rect: Rect,
  frustum: Frustum,
): [number, number] {
  const u = (clientX - rect.left) / rect.width;
  const v = (clientY - rect.top) / rect.height;
  return [
    frustum.left + u * (frustum.right - frustum.left),
    frustum.top - v * (frustum.top - frustum.bottom),
  ];
}

/** Client-space point of world (x, y); the inverse of clientToWorld. */
export function worldToClient(
  x: number,
  y: number,
  rect: Rect,
  frustum: Frustum,
): [number, number] {
  const u = (x - frustum.left) / (frustum.right - frustum.left);
  const v = (frustum.top - y) / (frustum.top - frustum.bottom);
  return [rect.left + u * rect.width, rect.top + v * rect.height];
}
