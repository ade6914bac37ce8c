import { describe, expect, it } from 'vitest';
import { INTERACTIVE_RESOLUTIONS } from '../../src/model/viewSettings';
import {
  framePixelRatio,
  LINE_DETAIL_PIXELS,
  lineDetail,
  MIN_SCALE,
  SOFTWARE_PIXEL_BUDGET,
  SOFTWARE_SEGMENT_BUDGET,
  type ResolutionContext,
} from '../../src/view/interactiveResolution';

const gpu = (restPixelRatio: number): ResolutionContext => ({
  restPixelRatio,
  cssWidth: 1000,
  cssHeight: 700,
  software: false,
});
const cpu = (cssWidth: number, cssHeight: number, restPixelRatio = 1): ResolutionContext => ({
  restPixelRatio,
  cssWidth,
  cssHeight,
  software: true,
});

describe('framePixelRatio', () => {
  it.each(INTERACTIVE_RESOLUTIONS)('is the rest ratio when not interacting (%s)', (mode) => {
    expect(framePixelRatio(mode, false, gpu(2))).toBe(2);
    expect(framePixelRatio(mode, false, cpu(700, 625))).toBe(1);
  });

  it('never lowers the resolution in full', () => {
    expect(framePixelRatio('full', true, gpu(2))).toBe(2);
    expect(framePixelRatio('full', true, cpu(4000, 3000))).toBe(1);
  });

  it('halves and quarters the rest ratio in 1/2 and 1/4', () => {
    expect(framePixelRatio('1/2', true, gpu(2))).toBe(1);
    expect(framePixelRatio('1/4', true, gpu(2))).toBe(0.5);
    expect(framePixelRatio('1/2', true, cpu(700, 625))).toBe(0.5);
  });

  it('auto on a GPU draws one buffer pixel per CSS pixel while moving and keeps 1x screens as ' +
      'they are', () => {
    expect(framePixelRatio('auto', true, gpu(2))).toBe(1);
    expect(framePixelRatio('auto', true, gpu(1.5))).toBe(1);
    expect(framePixelRatio('auto', true, gpu(1))).toBe(1);
  });

  it('auto on a software renderer keeps the drawing buffer within the pixel budget', () => {
    for (const [w, h] of [
      [700, 625],
      [1000, 700],
      [1280, 720],
    ]) {
      const r = framePixelRatio('auto', true, cpu(w, h));
      expect(r).toBeLessThan(1);
      expect(Math.floor(w * r) * Math.floor(h * r)).toBeLessThanOrEqual(SOFTWARE_PIXEL_BUDGET);
      // and uses it: within 1 % of the budget
      expect(w * r * (h * r)).toBeGreaterThan(0.99 * SOFTWARE_PIXEL_BUDGET);
    }
  });

  it('auto on a software renderer leaves a canvas already within the budget at full size', () => {
    expect(framePixelRatio('auto', true, cpu(400, 300))).toBe(1);
    // a Hi-DPI software screen still drops to 1x
    expect(framePixelRatio('auto', true, cpu(300, 200, 2))).toBe(1);
  });

  it('auto never goes below a quarter of the rest ratio, however big the canvas', () => {
    expect(framePixelRatio('auto', true, cpu(8000, 6000))).toBe(MIN_SCALE);
  });
});

describe('lineDetail', () => {
  it('is a power of two within (1/2, 1] of LINE_DETAIL_PIXELS drawing-buffer pixels', () => {
    for (const size of [1e-4, 0.003, 0.0311, 0.5, 1, 7.3]) {
      const detail = lineDetail(size, false)!;
      const limit = LINE_DETAIL_PIXELS * size;
      expect(detail.tolerance).toBeLessThanOrEqual(limit);
      expect(detail.tolerance).toBeGreaterThan(limit / 2);
      expect(Number.isInteger(Math.log2(detail.tolerance))).toBe(true);
      expect(detail.speedFraction).toBeGreaterThan(0);
    }
  });

  it('keeps the same tolerance while the pixel size moves a little (no rebuild per frame of an ' +
      'orbit)', () => {
    expect(lineDetail(0.03, false)).toEqual(lineDetail(0.031, false));
  });

  it('gives every vertex (null) for a size that is not a positive number', () => {
    for (const size of [0, -1, Number.NaN, Number.POSITIVE_INFINITY]) {
      expect(lineDetail(size, false)).toBeNull();
      expect(lineDetail(size, true)).toBeNull();
    }
  });

  it('bounds the segments on a software renderer only, at the same tolerance', () => {
    expect(lineDetail(0.03, false)!.segmentBudget).toBeUndefined();
    expect(lineDetail(0.03, true)).toEqual({
      ...lineDetail(0.03, false),
      segmentBudget: SOFTWARE_SEGMENT_BUDGET,
    });
  });
});
