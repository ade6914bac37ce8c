import { describe, expect, it } from 'vitest';
import {
  DARK_DIVERGING_RAMP,
  DIVERGING_RAMP,
  rampColor,
  vertexColorOf,
  writeByteRampColor,
  writeVertexRampColor,
} from '../../src/view/colormap';

describe('colour ramps', () => {
  it('the diverging ramp is blue below zero, grey at zero and red above', () => {
    const [low, mid, high] = [0, 0.5, 1].map((t) => rampColor(t, 'diverging'));
    const same = (a: number[], b: readonly number[]) =>
      a.forEach((x, c) => expect(x).toBeCloseTo(b[c], 12));
    same(low, DIVERGING_RAMP[0]);
    same(mid, DIVERGING_RAMP[4]);
    same(high, DIVERGING_RAMP[8]);
    expect(low[2]).toBeGreaterThan(low[0]);
    expect(high[0]).toBeGreaterThan(high[2]);
    expect(mid[0]).toBeCloseTo(mid[2], 6);
  });

  it('the slice ramp is darkest at zero', () => {
    const lightness = (t: number) => rampColor(t, 'dark diverging').reduce((a, b) => a + b);
    rampColor(0.5, 'dark diverging').forEach((x, c) =>
      expect(x).toBeCloseTo(DARK_DIVERGING_RAMP[3][c], 12),
    );
    for (const t of [0, 0.2, 0.4, 0.6, 0.8, 1])
      expect(lightness(t)).toBeGreaterThan(lightness(0.5));
  });

  it('writes vertex colours in linear RGB and texels in sRGB bytes of the same ramp', () => {
    const vertex = new Float32Array(3);
    writeVertexRampColor(1, vertex, 0, 'diverging');
    const linear = vertexColorOf(DIVERGING_RAMP[8]);
    for (let c = 0; c < 3; c++) expect(vertex[c]).toBeCloseTo(linear[c], 6);
    const bytes = new Uint8Array(4);
    writeByteRampColor(0, bytes, 0, 'diverging');
    expect(Array.from(bytes.subarray(0, 3))).toEqual(
      DIVERGING_RAMP[0].map((x) => Math.round(255 * x)),
    );
    // the speed ramp stays the default
    writeVertexRampColor(0, vertex, 0);
    const slow = vertexColorOf(rampColor(0));
    expect(vertex[0]).toBeCloseTo(slow[0], 6);
  });
});
