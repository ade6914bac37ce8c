import { Color } from 'three';
import { describe, expect, it } from 'vitest';
import { FrameLayer } from '../../src/view/frameLayer';

describe('FrameLayer', () => {
  it('draws T, N, B from the origin at the given length, coloured so the canvas shows red, ' +
      'green, ' +
      'blue as chosen (sRGB)', () => {
    const layer = new FrameLayer();
    layer.set([{ origin: [1, 2, 3], t: [1, 0, 0], n: [0, 1, 0], b: [0, 0, 1] }], [0.5]);
    const positions = Array.from(layer.object.geometry.getAttribute('position').array);
    expect(positions).toEqual([1, 2, 3, 1.5, 2, 3, 1, 2, 3, 1, 2.5, 3, 1, 2, 3, 1, 2, 3.5]);
    const colors = layer.object.geometry.getAttribute('color').array;
    // what three.js's sRGB output encoding makes of each axis's vertex colour (float32: 4 digits)
    const shown = (vertex: number) => {
      const c = new Color(
        colors[3 * vertex],
        colors[3 * vertex + 1],
        colors[3 * vertex + 2],
      ).convertLinearToSRGB();
      return [c.r, c.g, c.b];
    };
    const expected = [
      [1, 0.35, 0.3],
      [0.35, 0.9, 0.4],
      [0.35, 0.55, 1],
    ];
    expected.forEach((rgb, axis) => {
      for (const vertex of [2 * axis, 2 * axis + 1])
        shown(vertex).forEach((c, i) => expect(c).toBeCloseTo(rgb[i], 4));
    });
    // decoded: darker than the raw values (a raw 0.35 as linear would show as 0.63)
    expect(colors[1]).toBeLessThan(0.35);
    layer.dispose();
  });

  it('keeps its geometry while it stays empty (hidden frames on every solve), and clears one ' +
      'that ' +
      'was drawn', () => {
    const layer = new FrameLayer();
    const empty = layer.object.geometry;
    layer.set([], []);
    layer.set([], []);
    expect(layer.object.geometry).toBe(empty);
    layer.set([{ origin: [0, 0, 0], t: [1, 0, 0], n: [0, 1, 0], b: [0, 0, 1] }], [1]);
    expect(layer.object.geometry.getAttribute('position').count).toBe(6);
    layer.set([], []);
    expect(layer.object.geometry.getAttribute('position').count).toBe(0);
    layer.dispose();
  });
});
