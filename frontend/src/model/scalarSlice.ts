/**
 * A scalar of the solved field (model/flowScalars.ts) sampled on a grid over the drawing plane:
 * the box in 2D, the plane z = planeZ across the box in 3D. Cell-centred, (ny, nx) row-major, row
 * 0 at the box's low y. Filled a few rows at a time (fill), so the view can spread the work over
 * idle moments and drop it when a newer field arrives.
 */
import type { JetField } from './jetField';
import { type FlowScalar, ScalarProbe, scalarInfo, scalarRange } from './flowScalars';

export interface SliceGrid {
  readonly nx: number;
  readonly ny: number;
  /** The plane's box: x and y extents. */
  readonly min: readonly [number, number];
  readonly max: readonly [number, number];
  /** The plane's z (0 in 2D). */
  readonly z: number;
}

/** A grid of about `along` cells along the longer side of the box, square cells. */
export function sliceGrid(
  bounds: { readonly min: readonly number[]; readonly max: readonly number[] },
  along: number,
  z = 0,
): SliceGrid {
  const w = bounds.max[0] - bounds.min[0];
  const h = bounds.max[1] - bounds.min[1];
  const cell = Math.max(w, h) / along;
  return {
    nx: Math.max(2, Math.round(w / cell)),
    ny: Math.max(2, Math.round(h / cell)),
    min: [bounds.min[0], bounds.min[1]],
    max: [bounds.max[0], bounds.max[1]],
    z,
  };
}

export class ScalarSlice {
  readonly values: Float32Array;
  readonly signed: boolean;
  /** Rows filled so far. */
  rows = 0;
  private readonly probe: ScalarProbe;
  private readonly point: Float64Array;

  constructor(
    readonly field: JetField,
    readonly scalar: FlowScalar,
    readonly grid: SliceGrid,
  ) {
    this.values = new Float32Array(grid.nx * grid.ny);
    this.probe = new ScalarProbe(field, scalar);
    this.signed = scalarInfo(scalar, field.dim).signed;
    this.point = new Float64Array(field.dim);
    if (field.dim === 3) this.point[2] = grid.z;
  }

  get done(): boolean {
    return this.rows >= this.grid.ny;
  }

  /** Fill rows until all are done or `more()` says stop (checked after each row). */
  fill(more: () => boolean = () => true): void {
    const { nx, ny, min, max } = this.grid;
    const dx = (max[0] - min[0]) / nx;
    const dy = (max[1] - min[1]) / ny;
    while (this.rows < ny) {
      const j = this.rows;
      this.point[1] = min[1] + (j + 0.5) * dy;
      for (let i = 0; i < nx; i++) {
        this.point[0] = min[0] + (i + 0.5) * dx;
        this.values[j * nx + i] = this.probe.at(this.point);
      }
      this.rows += 1;
      if (!more()) return;
    }
  }

  /**
   * The colour range (model/flowScalars.ts scalarRange at the 99th percentile: the peaks at jet
   * centres do not wash out the rest; values past it draw at the ramp's ends).
   */
  range(): [number, number] {
    return scalarRange(this.values, this.values.length, this.signed, 0.99);
  }
}
