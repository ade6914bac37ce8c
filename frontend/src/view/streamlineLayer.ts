import { BufferAttribute, BufferGeometry, LineBasicMaterial, LineSegments } from 'three';
import type { Polyline } from '../api/types';
import { polylinesToSegments } from './segments';

export interface StreamlineStats {
  lineCount: number;
  vertexCount: number;
  segmentCount: number;
}

/** All streamlines as one LineSegments object, coloured per vertex by speed. */
export class StreamlineLayer {
  readonly object = new LineSegments(new BufferGeometry(), new LineBasicMaterial({ vertexColors: true }));
  private stats: StreamlineStats = { lineCount: 0, vertexCount: 0, segmentCount: 0 };

  constructor() {
    this.object.name = 'streamlines';
    this.object.frustumCulled = false;
  }

  get current(): StreamlineStats {
    return this.stats;
  }

  setLines(lines: readonly Polyline[]): StreamlineStats {
    const { positions, colors, lineCount, vertexCount, segmentCount } = polylinesToSegments(lines);
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(positions, 3));
    geometry.setAttribute('color', new BufferAttribute(colors, 3));
    this.object.geometry.dispose();
    this.object.geometry = geometry;
    this.stats = { lineCount, vertexCount, segmentCount };
    return this.stats;
  }

  dispose(): void {
    this.object.geometry.dispose();
    (this.object.material as LineBasicMaterial).dispose();
  }
}
