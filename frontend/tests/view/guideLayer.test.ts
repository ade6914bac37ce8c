import { Color } from 'three';
import { describe, expect, it } from 'vitest';
import { GuideLayer } from '../../src/view/guideLayer';

const box2 = { min: [-1, -2], max: [3, 4] };
const box3 = { min: [-1, -2, -3], max: [1, 2, 3] };

function vertices(layer: GuideLayer): number[][] {
  const a = layer.object.geometry.getAttribute('position').array;
  return Array.from({ length: a.length / 3 }, (_, i) => [a[3 * i], a[3 * i + 1], a[3 * i + 2]]);
}

describe('GuideLayer', () => {
  it('2D: the bounds rectangle alone, in the bounds colour (sRGB 0x3a4660 decoded)', () => {
    const layer = new GuideLayer();
    layer.set(2, box2, 0);
    expect(vertices(layer)).toHaveLength(8);
    const c = layer.object.geometry.getAttribute('color').array;
    const bounds = new Color(0x3a4660);
    for (let i = 0; i < 8; i++) {
      expect(c[3 * i]).toBeCloseTo(bounds.r, 6);
      expect(c[3 * i + 2]).toBeCloseTo(bounds.b, 6);
    }
    layer.dispose();
  });

  it('3D: box, ground grid, drawing-plane grid and axes are one line set (one draw call)', () => {
    const layer = new GuideLayer();
    layer.set(3, box3, 0.7);
    expect(layer.object.children).toHaveLength(0);
    const v = vertices(layer);
    // 12 box edges, two 13 x 13-line grids, 3 axes
    expect(v).toHaveLength(24 + 52 + 52 + 6);
    // the ground grid lies on the box's floor, the plane grid at z = 0.7, the axes at the low corner
    expect(v.filter((p) => Math.abs(p[1] - box3.min[1]) < 1e-6).length).toBeGreaterThanOrEqual(52);
    expect(v.filter((p) => Math.abs(p[2] - 0.7) < 1e-6)).toHaveLength(52);
    expect(v.some((p) => p[0] === box3.min[0] + 1 && p[1] === box3.min[1] && p[2] === box3.min[2])).toBe(true);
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
