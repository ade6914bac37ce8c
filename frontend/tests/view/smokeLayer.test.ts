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
    expect(layer.object.scale.toArray()).toEqual([6, 4, 1]);
    expect(layer.object.position.z).toBeLessThan(0);
    const [i, j] = [15, 10]; // a cell next to the centre: density close to the peak 1
    const d = grid.density[j * grid.nx + i];
    expect(layer.alphaAt(i, j)).toBe(Math.round(255 * (1 - Math.exp(-d / 0.5))));
    expect(layer.alphaAt(0, 0)).toBe(0);
    layer.set(null);
    expect(layer.visible).toBe(false);
    layer.dispose();
  });
});
