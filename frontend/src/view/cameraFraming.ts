/** Pure 3D view maths (no three.js, no DOM): where the perspective camera frames a box. */
import type { CameraPose } from '../interaction/cameraMemory';

/** The direction the camera looks at the box from (from above, a little to the right). */
const VIEW_DIRECTION: readonly [number, number, number] = [0.35, 0.3, 1];

export type { CameraPose };

/**
 * The pose that shows the whole box [min, max] (3 coordinates) for a perspective camera of
 * vertical field of view `fovDegrees` and `aspect` (width / height): the box's bounding sphere,
 * grown by `margin`, fits the narrower of the two fields of view, seen along VIEW_DIRECTION.
 */
export function frameBox(
  min: readonly number[],
  max: readonly number[],
  fovDegrees: number,
  aspect: number,
  margin = 1.08,
): CameraPose {
  if (!(aspect > 0) || !Number.isFinite(aspect))
    throw new RangeError(`aspect must be > 0, got ${aspect}`);
  const lo = [0, 1, 2].map((i) => min[i] ?? 0);
  const hi = [0, 1, 2].map((i) => max[i] ?? 0);
  const target = lo.map((l, i) => (l + hi[i]) / 2) as [number, number, number];
  const radius = Math.max(1e-9, Math.hypot(...lo.map((l, i) => hi[i] - l)) / 2) * margin;
  const vertical = (fovDegrees * Math.PI) / 180;
  const horizontal = 2 * Math.atan(Math.tan(vertical / 2) * aspect);
  const distance = radius / Math.sin(Math.min(vertical, horizontal) / 2);
  const length = Math.hypot(...VIEW_DIRECTION);
  const position = target.map((t, i) => t + (VIEW_DIRECTION[i] / length) * distance) as [
    number,
    number,
    number,
  ];
  return { position, target };
}
