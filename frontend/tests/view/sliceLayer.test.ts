import { LinearFilter, NearestFilter, type ShaderMaterial, type Texture } from 'three';
import { describe, expect, it } from 'vitest';
import { sliceGrid } from '../../src/model/scalarSlice';
import { DIVERGING_RAMP, VIEW_BACKGROUND } from '../../src/view/colormap';
import { SliceLayer } from '../../src/view/sliceLayer';

describe('SliceLayer', () => {
  const grid = sliceGrid({ min: [-1, -1], max: [1, 1] }, 2);
  const values = new Float32Array([-1, 0, 0, 1]);
  const image = { grid, values, range: [-1, 1] as [number, number], ramp: 'diverging' as const };

  it('2D: opaque, the ramp mixed with the background in its texels', () => {
    const layer = new SliceLayer();
    layer.set(image, 2);
    expect(layer.visible).toBe(true);
    expect(layer.object.material).toMatchObject({
      transparent: false,
      opacity: 1,
      depthTest: false,
    });
    const background = [16, 8, 0].map((shift) => (VIEW_BACKGROUND >> shift) & 255);
    const expected = DIVERGING_RAMP[0].map((x, k) =>
      Math.round(0.85 * Math.round(255 * x) + 0.15 * background[k]),
    );
    expect(layer.texel(0, 0)).toEqual(expected);
    expect(layer.object.position.z).toBeLessThan(0);
  });

  it('3D: translucent on the plane z, the ramp as is', () => {
    const layer = new SliceLayer();
    layer.set({ ...image, grid: { ...grid, z: 0.7 } }, 3);
    expect(layer.object.material).toMatchObject({
      transparent: true,
      opacity: 0.55,
      depthTest: true,
    });
    expect(layer.texel(1, 1)).toEqual(DIVERGING_RAMP[8].map((x) => Math.round(255 * x)));
    expect(layer.object.position.z).toBe(0.7);
    layer.set(null, 3);
    expect(layer.visible).toBe(false);
  });

  it('draws its texels as cells while asked, blended otherwise, the same bytes either way', () => {
    const layer = new SliceLayer();
    layer.set(image, 2);
    const texture = () => (layer.object.material as ShaderMaterial).uniforms.map.value as Texture;
    expect(texture().magFilter).toBe(LinearFilter);
    const texel = layer.texel(1, 1);
    layer.setNearest(true);
    expect([layer.filter, texture().magFilter, texture().minFilter]).toEqual([
      'nearest',
      NearestFilter,
      NearestFilter,
    ]);
    expect(layer.texel(1, 1)).toEqual(texel);
    layer.setNearest(false);
    expect(texture().magFilter).toBe(LinearFilter);
  });
});
