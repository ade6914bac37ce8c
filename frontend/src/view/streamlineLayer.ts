import { BufferAttribute, BufferGeometry, DynamicDrawUsage, LineBasicMaterial, LineSegments } from 'three';
import type { Polyline } from '../api/types';
import { polylinesToSegments, type SegmentDetail } from './segments';

export interface StreamlineStats {
  lineCount: number;
  /** Vertices received. */
  vertexCount: number;
  /** Segments drawn (fewer than vertexCount - lineCount while simplified). */
  segmentCount: number;
}

const sameDetail = (a: SegmentDetail | null, b: SegmentDetail | null): boolean =>
  a === b || (a !== null && b !== null && a.tolerance === b.tolerance && a.speedFraction === b.speedFraction);

/**
 * All streamlines as one LineSegments object, coloured per vertex by speed. The geometry and its
 * two GPU buffers are kept and rewritten in place (only the used range is uploaded, the draw
 * range cut to it); they grow, doubling, only when a set needs more room, so a drag's stream of
 * batches allocates no buffers. A level of detail (setDetail) draws the lines simplified: the
 * viewport asks for it while a gesture draws at the interactive resolution.
 */
export class StreamlineLayer {
  readonly object = new LineSegments(new BufferGeometry(), new LineBasicMaterial({ vertexColors: true }));
  private stats: StreamlineStats = { lineCount: 0, vertexCount: 0, segmentCount: 0 };
  private positions: BufferAttribute | null = null;
  private colors: BufferAttribute | null = null;
  private lines: readonly Polyline[] = [];
  private detail: SegmentDetail | null = null;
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
    this.lines = lines;
    return this.build();
  }

  /** Draw the lines within `detail` of the received ones from now on (null: every vertex). */
  setDetail(detail: SegmentDetail | null): StreamlineStats {
    if (sameDetail(detail, this.detail)) return this.stats;
    this.detail = detail;
    return this.build();
  }

  private build(): StreamlineStats {
    let geometry = this.object.geometry;
    const storage = (floats: number) => {
      const kept = this.positions?.array as Float32Array | undefined;
      if (kept && kept.length >= floats && this.colors) return { positions: kept, colors: this.colors.array as Float32Array };
      const room = Math.max(floats, 2 * (kept?.length ?? 0), 6 * 256);
      return { positions: new Float32Array(room), colors: new Float32Array(room) };
    };
    const { positions, colors, lineCount, vertexCount, segmentCount } = polylinesToSegments(this.lines, storage, this.detail ?? undefined);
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
