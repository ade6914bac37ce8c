/**
 * Interactive resolution: while a drag or a camera move is in progress the view may draw into a
 * smaller drawing buffer (the canvas keeps its CSS size; the browser scales the picture up), and
 * goes back to full resolution for the frame after the pointer is released. On a CPU rasteriser
 * (SwiftShader in headless Chromium) every frame's cost grows with its pixels, so fewer pixels
 * while moving is more frames; at rest the picture is always sharp. Frames drawn smaller also
 * draw the streamlines simplified to within a drawing-buffer pixel (lineDetail), and on a
 * software renderer thinned to a segment budget (SOFTWARE_SEGMENT_BUDGET): a software
 * rasteriser's cost for lines follows their segment count more than their pixels (the tornado
 * preset's 33 000 segments: 23 ms of a 29 ms frame at 366 x 326, 30 ms at 700 x 625; README
 * "Dragging in the editor").
 */
import type { InteractiveResolution } from '../model/viewSettings';
import type { SegmentDetail } from './segments';

/**
 * Auto on a software renderer: at most this many drawing-buffer pixels while interacting (about
 * half the width and height of the editor's canvas at 1000 x 700). bench/bench_drag.mjs on
 * SwiftShader, 2 cores: 250 000 pixels gave 1.02-1.10x the fps of full size, half size 1.24-1.26x.
 */
export const SOFTWARE_PIXEL_BUDGET = 120_000;
/** Never below this fraction of the CSS size (lines would turn to blocks). */
export const MIN_SCALE = 0.25;

export interface ResolutionContext {
  /** The pixel ratio used at rest (the device's, capped). */
  restPixelRatio: number;
  /** The canvas's CSS size in pixels. */
  cssWidth: number;
  cssHeight: number;
  /** Whether WebGL runs on a CPU rasteriser. */
  software: boolean;
}

/**
 * The renderer's pixel ratio for a frame: `restPixelRatio` when not interacting or in `full`;
 * `1/2` and `1/4` scale the rest ratio; `auto` draws at most one buffer pixel per CSS pixel (a
 * Hi-DPI screen drops to 1x while moving) and on a software renderer keeps the buffer within
 * SOFTWARE_PIXEL_BUDGET pixels.
 */
export function framePixelRatio(
  mode: InteractiveResolution,
  interacting: boolean,
  ctx: ResolutionContext,
): number {
  const rest = ctx.restPixelRatio;
  if (!interacting || mode === 'full') return rest;
  const floor = rest * MIN_SCALE;
  if (mode === '1/2') return rest / 2;
  if (mode === '1/4') return rest / 4;
  let ratio = Math.min(rest, 1);
  if (ctx.software) {
    const pixels = Math.max(1, ctx.cssWidth * ctx.cssHeight);
    ratio = Math.min(ratio, Math.sqrt(SOFTWARE_PIXEL_BUDGET / pixels));
  }
  return Math.max(floor, Math.min(rest, ratio));
}

/** Streamlines drawn at a reduced resolution stray at most this many drawing-buffer pixels... */
export const LINE_DETAIL_PIXELS = 1;
/** ...and their colour by at most this fraction of the speed ramp. */
const LINE_DETAIL_SPEED_FRACTION = 0.01;

/**
 * On a software renderer a frame drawn smaller draws at most this many streamline segments (every
 * k-th line past it, segments.ts lineStride): what a pan or orbit of a dense set costs is its
 * segments. The tornado preset's pan (12 281 segments simplified), bench_drag.mjs --compare,
 * 2026-12-21, 3 repeats interleaved in one browser: 43.1 fps without a budget against 59.4 with 4
 * 000 (every 4th line; run at 11:57 UTC); in a second run 58.9 with 4 000 against 54.5 with 8 000.
 */
export const SOFTWARE_SEGMENT_BUDGET = 4000;

/**
 * The streamlines' detail for a frame drawn smaller, given the world size of one drawing-buffer
 * pixel where the scene is nearest: a power of two at most LINE_DETAIL_PIXELS of those pixels,
 * so a camera that moves a little keeps the same simplified set; on a software renderer within
 * SOFTWARE_SEGMENT_BUDGET. Null (every vertex) when the size is not a positive number.
 */
export function lineDetail(worldPerBufferPixel: number, software: boolean): SegmentDetail | null {
  if (!(worldPerBufferPixel > 0) || !Number.isFinite(worldPerBufferPixel)) return null;
  const detail: SegmentDetail = {
    tolerance: 2 ** Math.floor(Math.log2(LINE_DETAIL_PIXELS * worldPerBufferPixel)),
    speedFraction: LINE_DETAIL_SPEED_FRACTION,
  };
  if (software) detail.segmentBudget = SOFTWARE_SEGMENT_BUDGET;
  return detail;
}
