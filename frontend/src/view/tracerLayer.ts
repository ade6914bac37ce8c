import { BufferAttribute, BufferGeometry, DynamicDrawUsage, Points, PointsMaterial } from 'three';
import { writeVertexRampColor } from './colormap';

/** Tracer dots as one Points object; positions and colours are rewritten in place each frame. */
export class TracerLayer {
  readonly object: Points;
  private readonly material = new PointsMaterial({
    size: 3,
    sizeAttenuation: false,
    vertexColors: true,
    depthTest: false,
    transparent: true,
    opacity: 0.9,
  });
  private positions = new Float32Array(0);
  private colors = new Float32Array(0);

  constructor() {
    this.object = new Points(new BufferGeometry(), this.material);
    this.object.name = 'tracers';
    this.object.frustumCulled = false;
    this.object.renderOrder = 4;
    this.object.visible = false;
  }

  get count(): number {
    return this.object.visible ? this.positions.length / 3 : 0;
  }

  /** Draw `count` dots at (count, dim) `points`, coloured by speed / maxSpeed; null hides them. */
  set(points: Float64Array | null, dim: 2 | 3, speeds?: Float64Array, maxSpeed = 0): void {
    if (!points) {
      this.object.visible = false;
      return;
    }
    const n = points.length / dim;
    if (this.positions.length !== 3 * n) {
      this.positions = new Float32Array(3 * n);
      this.colors = new Float32Array(3 * n);
      const geometry = new BufferGeometry();
      geometry.setAttribute(
        'position',
        new BufferAttribute(this.positions, 3).setUsage(DynamicDrawUsage),
      );
      geometry.setAttribute(
        'color',
        new BufferAttribute(this.colors, 3).setUsage(DynamicDrawUsage),
      );
      this.object.geometry.dispose();
      this.object.geometry = geometry;
    }
    for (let k = 0; k < n; k++) {
      this.positions[3 * k] = points[k * dim];
      this.positions[3 * k + 1] = points[k * dim + 1];
      this.positions[3 * k + 2] = dim === 3 ? points[k * dim + 2] : 0.02;
      writeVertexRampColor(
        maxSpeed > 0 && speeds ? 0.25 + (0.75 * speeds[k]) / maxSpeed : 1,
        this.colors,
        3 * k,
      );
    }
    this.object.geometry.attributes.position.needsUpdate = true;
    this.object.geometry.attributes.color.needsUpdate = true;
    this.object.visible = true;
  }

  dispose(): void {
    this.object.geometry.dispose();
    this.material.dispose();
  }
}
