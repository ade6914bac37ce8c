import type { Polyline } from '../api/types';
import { SPEED_RAMP } from './colormap';
import { simplifyPolyline } from './simplify';

export interface SegmentBuffers {
  /** xyz of segment endpoints, two vertices per segment: (2 * segments * 3) used, maybe more room. */
  positions: Float32Array;
  /** rgb per vertex, same layout as positions. */
  colors: Float32Array;
  lineCount: number;
  /** Polyline vertices received (sum of k over lines). */
  vertexCount: number;
  segmentCount: number;
}

/** Arrays with room for at least `floats` numbers each (a caller may hand back bigger ones it keeps). */
export type SegmentStorage = (floats: number) => { positions: Float32Array; colors: Float32Array };

const exactStorage: SegmentStorage = (floats) => ({ positions: new Float32Array(floats), colors: new Float32Array(floats) });

/** How far a drawn line may stray from the received one (view/simplify.ts); absent: every vertex. */
export interface SegmentDetail {
  /** World units. */
  tolerance: number;
  /** As a fraction of the fastest speed of the set (the colour ramp's top). */
  speedFraction: number;
}

/** Kept-vertex marks of the last simplified set, one per received vertex (reused). */
let marks = new Uint8Array(1024);

/**
 * Flatten polylines into line-segment pairs (one draw call), coloured by speed relative
 * to the fastest point. 2D points get z = 0. Lines with fewer than 2 points draw nothing.
 * `storage` may return arrays kept from an earlier call (a streamline layer reuses its GPU
 * buffers while dragging); only the first 6 * segmentCount numbers are written. With `detail`
 * each line is simplified first (view/simplify.ts): segmentCount counts the segments drawn.
 */
export function polylinesToSegments(lines: readonly Polyline[], storage: SegmentStorage = exactStorage, detail?: SegmentDetail): SegmentBuffers {
  let segmentCount = 0;
  let vertexCount = 0;
  let maxSpeed = 0;
  for (const line of lines) {
    vertexCount += line.points.length;
    for (const s of line.speeds) maxSpeed = Math.max(maxSpeed, s);
  }
  const simplified = detail !== undefined;
  if (simplified) {
    if (marks.length < vertexCount) marks = new Uint8Array(Math.max(vertexCount, 2 * marks.length));
    let offset = 0;
    for (const { points, speeds } of lines) {
      const kept = simplifyPolyline(points, speeds, detail.tolerance, detail.speedFraction * maxSpeed, marks.subarray(offset, offset + points.length));
      segmentCount += Math.max(0, kept - 1);
      offset += points.length;
    }
  } else {
    for (const line of lines) segmentCount += Math.max(0, line.points.length - 1);
  }
  const { positions, colors } = storage(segmentCount * 6);
  const last = SPEED_RAMP.length - 1;
  let o = 0;
  // the ramp inlined (colormap.rampColor): no array per vertex
  const put = (p: readonly number[], speed: number) => {
    positions[o] = p[0];
    positions[o + 1] = p[1];
    positions[o + 2] = p[2] ?? 0;
    const t = maxSpeed > 0 ? speed / maxSpeed : 0;
    const x = Number.isNaN(t) ? 0 : Math.min(1, Math.max(0, t)) * last;
    const i = Math.min(last - 1, Math.floor(x));
    const f = x - i;
    const a = SPEED_RAMP[i];
    const b = SPEED_RAMP[i + 1];
    colors[o] = a[0] + f * (b[0] - a[0]);
    colors[o + 1] = a[1] + f * (b[1] - a[1]);
    colors[o + 2] = a[2] + f * (b[2] - a[2]);
    o += 3;
  };
  let offset = 0;
  for (const { points, speeds } of lines) {
    if (simplified) {
      let from = -1;
      for (let k = 0; k < points.length; k++) {
        if (!marks[offset + k]) continue;
        if (from >= 0) {
          put(points[from], speeds[from]);
          put(points[k], speeds[k]);
        }
        from = k;
      }
    } else {
      for (let k = 0; k + 1 < points.length; k++) {
        put(points[k], speeds[k]);
        put(points[k + 1], speeds[k + 1]);
      }
    }
    offset += points.length;
  }
  return { positions, colors, lineCount: lines.length, vertexCount, segmentCount };
}
