/**
 * The tracer dots' trails (model/tracerTrails.ts) as one LineSegments object: each dot's last
 * positions joined, fading out toward the oldest, in the dot's speed colour.
 */
import { LineBasicMaterial, type LineSegments } from 'three';
import type { TracerTrails } from '../model/tracerTrails';
import { dynamicSegments, replaceGeometry } from './dynamicSegments';
import { writeVertexRampColor } from './colormap';

export class TrailLayer {
  readonly object: LineSegments;
  private readonly material = new LineBasicMaterial({
    vertexColors: true,
    transparent: true,
    depthWrite: false,
  });
  private positions = new Float32Array(0);
  private colors = new Float32Array(0);
  private segments = 0;
  private readonly rgb = new Float32Array(3);

  constructor() {
    this.object = dynamicSegments(this.material, 'tracer trails', 3);
  }

  /** Segments drawn (0 while hidden). */
  get count(): number {
    return this.object.visible ? this.segments : 0;
  }

  /** Draw `trails`, each coloured by its dot's speed / maxSpeed; null hides them. */
  set(trails: TracerTrails | null, speeds?: ArrayLike<number>, maxSpeed = 0): void {
    if (!trails) {
      this.object.visible = false;
      return;
    }
    const { count, length } = trails;
    const room = count * (length - 1);
    if (this.positions.length < 6 * room) this.grow(room);
    const { positions, colors, rgb } = this;
    let s = 0;
    for (let k = 0; k < count; k++) {
      const t = maxSpeed > 0 && speeds ? 0.25 + (0.75 * speeds[k]) / maxSpeed : 1;
      writeVertexRampColor(t, rgb, 0);
      const kept = trails.filled[k];
      for (let back = 0; back + 1 < kept; back++) {
        trails.positionAt(k, back, positions, 6 * s);
        trails.positionAt(k, back + 1, positions, 6 * s + 3);
        const near = 0.8 * (1 - back / (length - 1));
        const far = 0.8 * (1 - (back + 1) / (length - 1));
        colors.set(rgb, 8 * s);
        colors[8 * s + 3] = near;
        colors.set(rgb, 8 * s + 4);
        colors[8 * s + 7] = far;
        s += 1;
      }
    }
    this.segments = s;
    const geometry = this.object.geometry;
    geometry.setDrawRange(0, 2 * s);
    geometry.attributes.position.needsUpdate = true;
    geometry.attributes.color.needsUpdate = true;
    this.object.visible = true;
  }

  dispose(): void {
    this.object.geometry.dispose();
    this.material.dispose();
  }

  private grow(segments: number): void {
    this.positions = new Float32Array(6 * segments);
    this.colors = new Float32Array(8 * segments);
    replaceGeometry(this.object, { position: [this.positions, 3], color: [this.colors, 4] });
  }
}
