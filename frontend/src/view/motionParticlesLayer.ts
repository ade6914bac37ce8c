/**
 * The particles of a played motion (dynamics frames or keyframes), as dots over the scene: the
 * document's own glyphs stay where the design puts them, these show where the motion has taken
 * the particles at the frame on screen.
 */
import { BufferAttribute, BufferGeometry, Points, PointsMaterial } from 'three';

export class MotionParticlesLayer {
  readonly object: Points;
  private readonly geometry = new BufferGeometry();
  count = 0;

  constructor() {
    const material = new PointsMaterial({
      color: 0xffb347,
      size: 9,
      sizeAttenuation: false,
      depthTest: false,
      transparent: true,
    });
    this.object = new Points(this.geometry, material);
    this.object.renderOrder = 10;
    this.object.frustumCulled = false;
    this.object.visible = false;
  }

  /** Dots at `positions` (d numbers each; 2D at z = 0); null hides them. */
  set(positions: readonly (readonly number[])[] | null): void {
    if (!positions || positions.length === 0) {
      this.object.visible = false;
      this.count = 0;
      return;
    }
    const xyz = new Float32Array(positions.length * 3);
    positions.forEach((p, i) => xyz.set([p[0], p[1], p[2] ?? 0], 3 * i));
    this.geometry.setAttribute('position', new BufferAttribute(xyz, 3));
    this.geometry.computeBoundingSphere();
    this.count = positions.length;
    this.object.visible = true;
  }
}
