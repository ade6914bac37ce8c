import type { Polyline } from '../api/types';
import { unitOf } from '../model/flowScalars';
import { type RampName, writeVertexRampColor } from './colormap';
import { simplifyPolyline } from './simplify';

export interface SegmentBuffers {
  /**
   * xyz of segment endpoints, two vertices per segment: (2 * segments * 3) used, maybe more room.
   */
  positions: Float32Array;
  /** rgb per vertex, same layout as positions. */
  colors: Float32Array;
  /**
   * Arc length along its line at each vertex (one number per vertex), growing along the line's
   * vertex order, which is the direction of u (the server joins the backward half reversed to the
   * forward one): the moving dashes run along it.
   */
  arcs: Float32Array;
  lineCount: number;
  /** Polyline vertices received (sum of k over lines). */
  vertexCount: number;
  segmentCount: number;
  /** Lines drawn: every stride-th one (1: all; more only past a detail's segment budget). */
  stride: number;
}

/**
 * Arrays with room for at least `floats` numbers each, and arcs for floats / 3 (a caller may hand
 * back bigger ones it keeps; without arcs, exact ones are made).
 */
export type SegmentStorage = (floats: number) => {
  positions: Float32Array;
  colors: Float32Array;
  arcs?: Float32Array;
};

const exactStorage: SegmentStorage = (floats) => ({
  positions: new Float32Array(floats),
  colors: new Float32Array(floats),
  arcs: new Float32Array(floats / 3),
});

/** Colours from a scalar per received vertex instead of the speed (model/flowScalars.ts). */
export interface SegmentColoring {
  /** One value per received vertex, in line order (flat). */
  readonly values: Float32Array;
  /** The values at the ramp's ends. */
  readonly range: readonly [number, number];
  readonly ramp: RampName;
}

/**
 * How far a drawn line may stray from the received one (view/simplify.ts); absent: every vertex.
 */
export interface SegmentDetail {
  /** World units. */
  tolerance: number;
  /** As a fraction of the fastest speed of the set (the colour ramp's top). */
  speedFraction: number;
  /**
   * At most this many segments: a set that simplifies to more draws every k-th line only, k the
   * smallest power of two that fits (lineStride; absent: every line).
   */
  segmentBudget?: number;
}

/**
 * The lines drawn within `budget` segments: every `stride`-th (line j drawn when j % stride == 0),
 * the smallest power of two that fits, and the segments they hold. Consecutive lines of a set are
 * usually neighbours (the 2D evenly spaced pass seeds each from the last; 3D seeds go along grids,
 * rings and curves), so every k-th one thins the set evenly; powers of two nest (stride 4 draws a
 * part of what stride 2 drew), so a set that grows batch by batch while a gesture is held loses
 * lines as its stride rises but does not swap them for others.
 */
export function lineStride(
  segmentsPerLine: ArrayLike<number>,
  lineCount: number,
  budget: number | undefined,
): { stride: number; segments: number } {
  const total = (stride: number) => {
    let sum = 0;
    for (let j = 0; j < lineCount; j += stride) sum += segmentsPerLine[j];
    return sum;
  };
  let stride = 1;
  let segments = total(1);
  while (budget !== undefined && segments > budget && stride < lineCount) {
    stride *= 2;
    segments = total(stride);
  }
  return { stride, segments };
}

/**
 * Kept-vertex marks of the last simplified set, one per received vertex, and its segments per line
 * (reused).
 */
let marks = new Uint8Array(1024);
let segmentsPerLine = new Uint32Array(256);

/**
 * Flatten polylines into line-segment pairs (one draw call), coloured by speed relative
 * to the fastest point, or by `coloring`'s values over its range. 2D points get z = 0. Lines with
 * fewer than 2 points draw nothing.
 * `storage` may return arrays kept from an earlier call (a streamline layer reuses its GPU
 * buffers while dragging); only the first 6 * segmentCount numbers are written. With `detail`
 * each line is simplified first (view/simplify.ts), and only every `stride`-th one drawn past its
 * segment budget: segmentCount counts the segments drawn.
 */
export function polylinesToSegments(
  lines: readonly Polyline[],
  storage: SegmentStorage = exactStorage,
  detail?: SegmentDetail,
  coloring?: SegmentColoring | null,
): SegmentBuffers {
  let segmentCount = 0;
  let vertexCount = 0;
  let maxSpeed = 0;
  for (const line of lines) {
    vertexCount += line.points.length;
    for (const s of line.speeds) maxSpeed = Math.max(maxSpeed, s);
  }
  const simplified = detail !== undefined;
  let stride = 1;
  if (simplified) {
    if (marks.length < vertexCount) marks = new Uint8Array(Math.max(vertexCount, 2 * marks.length));
    if (segmentsPerLine.length < lines.length)
      segmentsPerLine = new Uint32Array(Math.max(lines.length, 2 * segmentsPerLine.length));
    let offset = 0;
    lines.forEach(({ points, speeds }, j) => {
      const kept = simplifyPolyline(
        points,
        speeds,
        detail.tolerance,
        detail.speedFraction * maxSpeed,
        marks.subarray(offset, offset + points.length),
      );
      segmentsPerLine[j] = Math.max(0, kept - 1);
      offset += points.length;
    });
    ({ stride, segments: segmentCount } = lineStride(
      segmentsPerLine,
      lines.length,
      detail.segmentBudget,
    ));
  } else {
    for (const line of lines) segmentCount += Math.max(0, line.points.length - 1);
  }
  const given = storage(segmentCount * 6);
  const { positions, colors } = given;
  const arcs = given.arcs ?? new Float32Array(segmentCount * 2);
  // each drawn vertex is computed once and written as the end of one segment and the start of
  // the next
  let arc = 0;
  const write = (at: number, p: readonly number[], speed: number, vertex: number) => {
    if (at > 0 && drawnInLine > 0) {
      const dz = (p[2] ?? 0) - positions[at - 1];
      arc += Math.hypot(p[0] - positions[at - 3], p[1] - positions[at - 2], dz);
    }
    positions[at] = p[0];
    positions[at + 1] = p[1];
    positions[at + 2] = p[2] ?? 0;
    arcs[at / 3] = arc;
    if (coloring)
      writeVertexRampColor(
        unitOf(coloring.values[vertex], coloring.range),
        colors,
        at,
        coloring.ramp,
      );
    else writeVertexRampColor(maxSpeed > 0 ? speed / maxSpeed : 0, colors, at);
  };
  const copy = (from: number, to: number) => {
    for (let c = 0; c < 3; c++) {
      positions[to + c] = positions[from + c];
      colors[to + c] = colors[from + c];
    }
    arcs[to / 3] = arcs[from / 3];
  };
  let drawnInLine = 0;
  let o = 0;
  let offset = 0;
  for (let j = 0; j < lines.length; j++) {
    const { points, speeds } = lines[j];
    if (j % stride !== 0) {
      offset += points.length;
      continue;
    }
    let drawn = 0;
    arc = 0;
    drawnInLine = 0;
    // simplifyPolyline always keeps a line's last vertex: it ends the last segment either way
    const last = points.length - 1;
    for (let k = 0; k <= last; k++) {
      if (simplified && !marks[offset + k]) continue;
      write(o, points[k], speeds[k], offset + k);
      drawnInLine += 1;
      if (drawn > 0 && k < last) {
        // the end of the segment just written is the start of the next one
        copy(o, o + 3);
        o += 3;
      }
      o += 3;
      drawn += 1;
    }
    // a line of one drawn vertex wrote a start with no end: take it back
    if (drawn === 1) o -= 3;
    offset += points.length;
  }
  return { positions, colors, arcs, lineCount: lines.length, vertexCount, segmentCount, stride };
}
