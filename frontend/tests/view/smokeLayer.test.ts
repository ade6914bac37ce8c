import { Mesh } from 'three';
import { describe, expect, it } from 'vitest';
import { SmokeGrid } from '../../src/model/smoke';
import { SmokeLayer } from '../../src/view/smokeLayer';

describe('SmokeLayer', () => {
  it('covers the box with the density as opacity 1 - exp(-d / scale), under the lines', () => {
    const grid = new SmokeGrid({ bounds: { min: [-3, -2], max: [3, 2] }, resolution: 30 });
    grid.addPuff({ position: [0, 0], radius: 0.4, amount: 2 * Math.PI * 0.4 ** 2 });
    const layer = new SmokeLayer();
    expect(layer.visible).toBe(false);
    layer.set(grid, 0.5);
    expect(layer.visible).toBe(true);
    // in 2D the layer draws one plane over the box (its 3D points stay hidden)
    const plane = layer.object.children.find((child) => child instanceof Mesh);
    expect(plane?.visible).toBe(true);
    expect(plane?.scale.toArray()).toEqual([6, 4, 1]);
    expect(plane?.position.toArray()).toEqual([0, 0, expect.any(Number)]);
    expect(plane?.position.z).toBeLessThan(0);
    const [i, j] = [15, 10]; // a cell next to the centre: density close to the peak 1
    const d = grid.density[j * grid.nx + i];
    expect(layer.alphaAt(i, j)).toBe(Math.round(255 * (1 - Math.exp(-d / 0.5))));
    expect(layer.alphaAt(0, 0)).toBe(0);
    layer.set(null);
    expect(layer.visible).toBe(false);
    layer.dispose();
  });
});
