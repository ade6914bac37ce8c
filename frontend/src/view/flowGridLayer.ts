/**
 * The lattice carried by the flow (model/flowGrid.ts) as thin lines over the scene: each grid
 * line's vertices joined in order, faint enough that the particles and streamlines stay readable.
 */
import { LineBasicMaterial, type LineSegments } from 'three';
import type { FlowGrid } from '../model/flowGrid';
import { dynamicSegments, replaceGeometry } from './dynamicSegments';

export class FlowGridLayer {
  readonly object: LineSegments;
  private readonly material = new LineBasicMaterial({
    color: 0x9fd3ff,
    transparent: true,
    opacity: 0.45,
    depthWrite: false,
  });
  private positions = new Float32Array(0);
  private segments = 0;

  constructor() {
    this.object = dynamicSegments(this.material, 'flow grid', 2);
  }

  /** Segments drawn (0 while hidden). */
  get count(): number {
    return this.object.visible ? this.segments : 0;
  }

  /** Draw the grid's lines where its vertices are now (2D at z = 0); null hides them. */
  set(grid: FlowGrid | null): void {
    if (!grid) {
      this.object.visible = false;
      return;
    }
    const { points, dim, samples } = grid;
    const lineCount = 2 * grid.lines;
    const room = lineCount * (samples - 1);
    if (this.positions.length !== 6 * room) this.grow(room);
    const out = this.positions;
    let o = 0;
    const put = (v: number) => {
      out[o] = points[v * dim];
      out[o + 1] = points[v * dim + 1];
      out[o + 2] = dim === 3 ? points[v * dim + 2] : 0;
      o += 3;
    };
    for (let line = 0; line < lineCount; line++) {
      for (let k = 0; k + 1 < samples; k++) {
        put(line * samples + k);
        put(line * samples + k + 1);
      }
    }
    this.segments = room;
    this.object.geometry.attributes.position.needsUpdate = true;
    this.object.visible = true;
  }

  dispose(): void {
    this.object.geometry.dispose();
    this.material.dispose();
  }

  private grow(segments: number): void {
    this.positions = new Float32Array(6 * segments);
    replaceGeometry(this.object, { position: [this.positions, 3] });
  }
}
