import { BufferAttribute, BufferGeometry, DynamicDrawUsage, LineBasicMaterial, LineSegments } from 'three';
import type { Polyline } from '../api/types';
import { polylinesToSegments } from './segments';

export interface StreamlineStats {
  lineCount: number;
  vertexCount: number;
  segmentCount: number;
}

/**
 * All streamlines as one LineSegments object, coloured per vertex by speed. The geometry and its
 * two GPU buffers are kept and rewritten in place (only the used range is uploaded, the draw
 * range cut to it); they grow, doubling, only when a set needs more room, so a drag's stream of
 * batches allocates no buffers.
 */
export class StreamlineLayer {
  readonly object = new LineSegments(new BufferGeometry(), new LineBasicMaterial({ vertexColors: true }));
  private stats: StreamlineStats = { lineCount: 0, vertexCount: 0, segmentCount: 0 };
  private positions: BufferAttribute | null = null;
  private colors: BufferAttribute | null = null;
  /** GPU buffers made so far (a probe for the tests: stays put while sets fit). */
  allocations = 0;

  constructor() {
    this.object.name = 'streamlines';
    this.object.frustumCulled = false;
    this.object.geometry.setDrawRange(0, 0);
  }

  get current(): StreamlineStats {
    return this.stats;
  }

  setLines(lines: readonly Polyline[]): StreamlineStats {
    let geometry = this.object.geometry;
    const { positions, colors, lineCount, vertexCount, segmentCount } = polylinesToSegments(lines, (floats) => {
      const kept = this.positions?.array as Float32Array | undefined;
      if (kept && kept.length >= floats && this.colors) return { positions: kept, colors: this.colors.array as Float32Array };
      const room = Math.max(floats, 2 * (kept?.length ?? 0), 6 * 256);
      return { positions: new Float32Array(room), colors: new Float32Array(room) };
    });
    if (positions !== this.positions?.array) {
      // grown: a new geometry, the old one's GPU buffers freed now
      geometry.dispose();
      geometry = new BufferGeometry();
      this.object.geometry = geometry;
      this.positions = new BufferAttribute(positions, 3).setUsage(DynamicDrawUsage);
      this.colors = new BufferAttribute(colors, 3).setUsage(DynamicDrawUsage);
      geometry.setAttribute('position', this.positions);
      geometry.setAttribute('color', this.colors);
      this.allocations += 1;
    } else if (segmentCount > 0) {
      for (const attribute of [this.positions, this.colors!]) {
        attribute.clearUpdateRanges();
        attribute.addUpdateRange(0, segmentCount * 6);
        attribute.needsUpdate = true;
      }
    }
    geometry.setDrawRange(0, segmentCount * 2);
    this.stats = { lineCount, vertexCount, segmentCount };
    return this.stats;
  }

  dispose(): void {
    this.object.geometry.dispose();
    (this.object.material as LineBasicMaterial).dispose();
  }
}
