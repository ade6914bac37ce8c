import { BufferAttribute, BufferGeometry, LineBasicMaterial, LineSegments } from 'three';
import { vertexColorOf } from './colormap';
import type { Frame } from './frames';

/**
 * Axis colours as shown (sRGB), decoded once to the linear values vertex colours take: three.js
 * encodes its output to sRGB, and raw sRGB values as vertex colours draw lighter than these.
 */
const AXIS_COLORS: readonly (readonly [number, number, number])[] = [
  [1, 0.35, 0.3], // T
  [0.35, 0.9, 0.4], // N
  [0.35, 0.55, 1], // B
];
const COLORS = AXIS_COLORS.map(vertexColorOf);

/** Local frames as three short coloured segments each: T red, N green, B blue. */
export class FrameLayer {
  readonly object = new LineSegments(
    new BufferGeometry(),
    new LineBasicMaterial({ vertexColors: true, depthTest: false }),
  );
  /** Frames drawn now. */
  private count = 0;

  constructor() {
    this.object.name = 'frames';
    this.object.frustumCulled = false;
    this.object.renderOrder = 6;
  }

  /** `lengths[k]` is the drawn length of frame k's axes (world units). */
  set(frames: readonly Frame[], lengths: readonly number[]): void {
    // hidden frames stay hidden on every solve of a drag: no new (empty) geometry each time
    if (frames.length === 0 && this.count === 0) return;
    this.count = frames.length;
    const positions: number[] = [];
    const colors: number[] = [];
    frames.forEach((f, k) => {
      [f.t, f.n, f.b].forEach((axis, j) => {
        const l = lengths[k];
        positions.push(
          ...f.origin,
          f.origin[0] + l * axis[0],
          f.origin[1] + l * axis[1],
          f.origin[2] + l * axis[2],
        );
        colors.push(...COLORS[j], ...COLORS[j]);
      });
    });
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(new Float32Array(positions), 3));
    geometry.setAttribute('color', new BufferAttribute(new Float32Array(colors), 3));
    this.object.geometry.dispose();
    this.object.geometry = geometry;
  }

  dispose(): void {
    this.object.geometry.dispose();
    (this.object.material as LineBasicMaterial).dispose();
  }
}
