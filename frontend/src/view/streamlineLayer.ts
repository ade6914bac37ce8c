import {
  BufferAttribute,
  BufferGeometry,
  type Camera,
  DynamicDrawUsage,
  LineSegments,
  Vector3,
} from 'three';
import type { Polyline } from '../api/types';
import { polylinesToSegments, type SegmentColoring, type SegmentDetail } from './segments';
import { StreamlineMaterial } from './streamlineMaterial';

export interface StreamlineStats {
  lineCount: number;
  /** Vertices received. */
  vertexCount: number;
  /** Segments drawn (fewer than vertexCount - lineCount while simplified). */
  segmentCount: number;
  /** Every how many lines one is drawn (1: all; more while simplified past a segment budget). */
  stride: number;
}

const sameDetail = (a: SegmentDetail | null, b: SegmentDetail | null): boolean =>
  a === b ||
  (a !== null &&
    b !== null &&
    a.tolerance === b.tolerance &&
    a.speedFraction === b.speedFraction &&
    a.segmentBudget === b.segmentBudget);

/**
 * One geometry of segments and its two GPU buffers, rewritten in place (only the used range is
 * uploaded, the draw range cut to it); they grow, doubling, only when a set needs more room, so
 * a drag's stream of batches allocates no buffers. Remembers which lines and detail it holds.
 */
class SegmentSet {
  geometry = new BufferGeometry();
  stats: StreamlineStats = { lineCount: 0, vertexCount: 0, segmentCount: 0, stride: 1 };
  /** What the buffers hold now (null: nothing built yet). */
  built: {
    lines: readonly Polyline[];
    detail: SegmentDetail | null;
    coloring: SegmentColoring | null;
  } | null = null;
  /** GPU buffer pairs made, and sets written, so far. */
  allocations = 0;
  builds = 0;
  private positions: BufferAttribute | null = null;
  private colors: BufferAttribute | null = null;
  private arcs: BufferAttribute | null = null;

  constructor() {
    this.geometry.setDrawRange(0, 0);
  }

  holds(
    lines: readonly Polyline[],
    detail: SegmentDetail | null,
    coloring: SegmentColoring | null,
  ): boolean {
    return (
      this.built !== null &&
      this.built.lines === lines &&
      this.built.coloring === coloring &&
      sameDetail(this.built.detail, detail)
    );
  }

  build(
    lines: readonly Polyline[],
    detail: SegmentDetail | null,
    coloring: SegmentColoring | null,
  ): StreamlineStats {
    const storage = (floats: number) => {
      const kept = this.positions?.array as Float32Array | undefined;
      if (kept && kept.length >= floats && this.colors && this.arcs)
        return {
          positions: kept,
          colors: this.colors.array as Float32Array,
          arcs: this.arcs.array as Float32Array,
        };
      const room = Math.max(floats, 2 * (kept?.length ?? 0), 6 * 256);
      return {
        positions: new Float32Array(room),
        colors: new Float32Array(room),
        arcs: new Float32Array(room / 3),
      };
    };
    const { positions, colors, arcs, lineCount, vertexCount, segmentCount, stride } =
      polylinesToSegments(lines, storage, detail ?? undefined, coloring);
    if (positions !== this.positions?.array) {
      // grown: a new geometry, the old one's GPU buffers freed now
      this.geometry.dispose();
      this.geometry = new BufferGeometry();
      this.positions = new BufferAttribute(positions, 3).setUsage(DynamicDrawUsage);
      this.colors = new BufferAttribute(colors, 3).setUsage(DynamicDrawUsage);
      this.arcs = new BufferAttribute(arcs, 1).setUsage(DynamicDrawUsage);
      this.geometry.setAttribute('position', this.positions);
      this.geometry.setAttribute('color', this.colors);
      this.geometry.setAttribute('arc', this.arcs);
      this.allocations += 1;
    } else if (segmentCount > 0) {
      for (const attribute of [this.positions, this.colors!, this.arcs!]) {
        attribute.clearUpdateRanges();
        attribute.addUpdateRange(0, segmentCount * 2 * attribute.itemSize);
        attribute.needsUpdate = true;
      }
    }
    this.geometry.setDrawRange(0, segmentCount * 2);
    this.stats = { lineCount, vertexCount, segmentCount, stride };
    this.built = { lines, detail, coloring };
    this.builds += 1;
    return this.stats;
  }

  dispose(): void {
    this.geometry.dispose();
  }
}

/**
 * All streamlines as one LineSegments object, coloured per vertex by speed or by a scalar of the
 * flow view (setColoring), with moving dashes and a depth cue (StreamlineMaterial). A level of
 * detail (setDetail) draws the lines simplified: the viewport asks for it while a gesture draws at
 * the interactive resolution. The sharp set and the simplified one live in buffers of their own, so
 * a camera gesture over unchanged lines switches between them without rebuilding either (the
 * tornado's 33 000 segments: about 10 ms to simplify, 3 ms to write out again), and the
 * simplified set can be made beforehand in idle time (prepareDetail).
 */
export class StreamlineLayer {
  // each keeps its last set (and its GPU buffers) until it is drawn again: the sharp one through
  // a particle drag, the simplified one at rest
  private readonly sharp = new SegmentSet();
  private readonly simplified = new SegmentSet();
  readonly material = new StreamlineMaterial();
  readonly object = new LineSegments(this.sharp.geometry, this.material);
  private lines: readonly Polyline[] = [];
  private detail: SegmentDetail | null = null;
  private coloring: SegmentColoring | null = null;
  /** A colouring given for lines not set yet (the flow view colours a set before it is drawn). */
  private nextColoring: { lines: readonly Polyline[]; coloring: SegmentColoring } | null = null;

  /** The box the depth cue spans (null: none, the 2D view). */
  private depthBox: { centre: Vector3; radius: number } | null = null;

  constructor() {
    this.object.name = 'streamlines';
    this.object.frustumCulled = false;
    this.object.onBeforeRender = (_renderer, _scene, camera) => this.fitDepthCue(camera);
  }

  /**
   * Fade the lines from the near side of `bounds` to its far side, as seen from the camera of
   * each frame (null: no depth cue).
   */
  setDepthCue(bounds: { readonly min: readonly number[]; readonly max: readonly number[] } | null) {
    if (!bounds) {
      this.depthBox = null;
      this.material.setDepthRange(0, 0);
      return;
    }
    const lo = new Vector3(bounds.min[0], bounds.min[1], bounds.min[2] ?? 0);
    const hi = new Vector3(bounds.max[0], bounds.max[1], bounds.max[2] ?? 0);
    const centre = lo.clone().add(hi).multiplyScalar(0.5);
    this.depthBox = { centre, radius: hi.distanceTo(lo) / 2 };
  }

  private fitDepthCue(camera: Camera): void {
    const box = this.depthBox;
    if (!box) return;
    const distance = camera.position.distanceTo(box.centre);
    this.material.setDepthRange(Math.max(0, distance - box.radius), distance + box.radius);
  }

  get current(): StreamlineStats {
    return this.drawn.stats;
  }

  /** GPU buffers made so far (a probe for the tests: stays put while sets fit). */
  get allocations(): number {
    return this.sharp.allocations + this.simplified.allocations;
  }

  /**
   * Sets of segments written so far, sharp or simplified (a probe: a switch of detail over prepared
   * lines adds none).
   */
  get builds(): number {
    return this.sharp.builds + this.simplified.builds;
  }

  setLines(lines: readonly Polyline[]): StreamlineStats {
    const next = this.nextColoring;
    this.nextColoring = null;
    // the same set again keeps its colouring; a new one takes the one given for it, or speed
    if (next?.lines === lines) this.coloring = next.coloring;
    else if (lines !== this.lines) this.coloring = null;
    this.lines = lines;
    return this.show();
  }

  get drawnLines(): readonly Polyline[] {
    return this.lines;
  }

  /**
   * Colour `lines` by `coloring` (its values one per received vertex of these lines); null: by
   * speed. Lines not drawn yet take it when they are set (one build, not two); other lines set
   * later go back to speed until they are given a colouring.
   */
  setColoring(lines: readonly Polyline[], coloring: SegmentColoring | null): StreamlineStats {
    if (lines !== this.lines) {
      this.nextColoring = coloring ? { lines, coloring } : null;
      return this.drawn.stats;
    }
    if (coloring === this.coloring) return this.drawn.stats;
    this.coloring = coloring;
    return this.show();
  }

  /** Draw the lines within `detail` of the received ones from now on (null: every vertex). */
  setDetail(detail: SegmentDetail | null): StreamlineStats {
    if (sameDetail(detail, this.detail)) return this.drawn.stats;
    this.detail = detail;
    return this.show();
  }

  /**
   * Simplify the current lines to `detail` now, without drawing them so, for a later
   * setDetail(detail) (the viewport calls this when idle, with the detail its next gesture will
   * ask for). Nothing to do while a detail is drawn (a gesture is on) or when they are prepared at
   * this one already.
   */
  prepareDetail(detail: SegmentDetail): void {
    if (this.detail !== null || this.simplified.holds(this.lines, detail, this.coloring)) return;
    this.simplified.build(this.lines, detail, this.coloring);
  }

  /**
   * The detail the current lines are prepared at (prepareDetail) while drawn sharp; null when none.
   */
  get preparedDetail(): SegmentDetail | null {
    const built = this.simplified.built;
    return this.detail === null &&
      built !== null &&
      built.lines === this.lines &&
      built.coloring === this.coloring
      ? built.detail
      : null;
  }

  private get drawn(): SegmentSet {
    return this.detail === null ? this.sharp : this.simplified;
  }

  /** Point the object at the buffers for the current detail, built for the current lines. */
  private show(): StreamlineStats {
    const buffers = this.drawn;
    if (!buffers.holds(this.lines, this.detail, this.coloring))
      buffers.build(this.lines, this.detail, this.coloring);
    this.object.geometry = buffers.geometry;
    return buffers.stats;
  }

  dispose(): void {
    this.sharp.dispose();
    this.simplified.dispose();
    this.material.dispose();
  }
}
