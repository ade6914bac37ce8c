import type { Polyline } from '../api/types';
import { rampColor } from './colormap';

export interface SegmentBuffers {
  /** xyz of segment endpoints, two vertices per segment: (2 * segments * 3). */
  positions: Float32Array;
  /** rgb per vertex, same layout as positions. */
  colors: Float32Array;
  lineCount: number;
  /** Polyline vertices received (sum of k over lines). */
  vertexCount: number;
  segmentCount: number;
}

/**
 * Flatten polylines into line-segment pairs (one draw call), coloured by speed relative
 * to the fastest point. 2D points get z = 0. Lines with fewer than 2 points draw nothing.
 */
export function polylinesToSegments(lines: readonly Polyline[]): SegmentBuffers {
  let segmentCount = 0;
  let vertexCount = 0;
  let maxSpeed = 0;
  for (const line of lines) {
    vertexCount += line.points.length;
    segmentCount += Math.max(0, line.points.length - 1);
    for (const s of line.speeds) maxSpeed = Math.max(maxSpeed, s);
  }
  const positions = new Float32Array(segmentCount * 6);
  const colors = new Float32Array(segmentCount * 6);
  let o = 0;
  const put = (p: number[], speed: number) => {
    positions.set([p[0], p[1], p[2] ?? 0], o);
    colors.set(rampColor(maxSpeed > 0 ? speed / maxSpeed : 0), o);
    o += 3;
  };
  for (const { points, speeds } of lines) {
    for (let k = 0; k + 1 < points.length; k++) {
      put(points[k], speeds[k]);
      put(points[k + 1], speeds[k + 1]);
    }
  }
  return { positions, colors, lineCount: lines.length, vertexCount, segmentCount };
}
