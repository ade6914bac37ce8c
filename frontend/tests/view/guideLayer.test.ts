import { Color } from 'three';
import { describe, expect, it } from 'vitest';
import { GuideLayer } from '../../src/view/guideLayer';

const box2 = { min: [-1, -2], max: [3, 4] };
const box3 = { min: [-1, -2, -3], max: [1, 2, 3] };

function colors(layer: GuideLayer): number[][] {
  const a = layer.object.geometry.getAttribute('color').array;
  return Array.from({ length: a.length / 3 }, (_, i) => [a[3 * i], a[3 * i + 1], a[3 * i + 2]]);
}

function vertices(layer: GuideLayer): number[][] {
  const a = layer.object.geometry.getAttribute('position').array;
  return Array.from({ length: a.length / 3 }, (_, i) => [a[3 * i], a[3 * i + 1], a[3 * i + 2]]);
}

describe('GuideLayer', () => {
  it('2D: the bounds rectangle alone, in the bounds colour (sRGB 0x3a4660 decoded)', () => {
    const layer = new GuideLayer();
    layer.set(2, box2, 0);
    expect(vertices(layer)).toHaveLength(8);
    const bounds = new Color(0x3a4660);
    for (const c of colors(layer))
      [bounds.r, bounds.g, bounds.b].forEach((x, i) => expect(c[i]).toBeCloseTo(x, 6));
    // decoded from sRGB, as a LineBasicMaterial colour is: darker than the raw 0x3a / 0xff
    expect(bounds.r).toBeLessThan(0x3a / 0xff);
    layer.dispose();
  });

  it('3D: box, ground grid, drawing-plane grid and axes are one line set (one draw call)', () => {
    const layer = new GuideLayer();
    layer.set(3, box3, 0.7);
    const v = vertices(layer);
    // two 13 x 13-line grids, 12 box edges, 3 axes, in the order they overdraw each other
    expect(v).toHaveLength(52 + 52 + 24 + 6);
    // the box's edges in the bounds colour (the grids' and axes' colours are three.js's helpers)
    const c = colors(layer);
    const hex = (i: number) => new Color(c[i][0], c[i][1], c[i][2]).getHex();
    expect(new Set(Array.from({ length: 24 }, (_, i) => hex(104 + i)))).toEqual(
      new Set([0x3a4660]),
    );
    // the ground grid lies on the box's floor, the plane grid at z = 0.7, the axes at the low
    // corner
    expect(v.filter((p) => Math.abs(p[1] - box3.min[1]) < 1e-6).length).toBeGreaterThanOrEqual(52);
    expect(v.filter((p) => Math.abs(p[2] - 0.7) < 1e-6)).toHaveLength(52);
    expect(
      v.some((p) => p[0] === box3.min[0] + 1 && p[1] === box3.min[1] && p[2] === box3.min[2]),
    ).toBe(true);
    layer.dispose();
  });

  it('moves the plane grid with the drawing plane, freeing the old geometry', () => {
    const layer = new GuideLayer();
    layer.set(3, box3, 0.7);
    const before = layer.object.geometry;
    let freed = false;
    before.addEventListener('dispose', () => (freed = true));
    layer.set(3, box3, -1.3);
    expect(freed).toBe(true);
    const v = vertices(layer);
    expect(v.filter((p) => Math.abs(p[2] + 1.3) < 1e-6)).toHaveLength(52);
    expect(v.filter((p) => Math.abs(p[2] - 0.7) < 1e-6)).toHaveLength(0);
    layer.dispose();
  });
});
