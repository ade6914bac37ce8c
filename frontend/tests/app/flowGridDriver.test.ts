// @vitest-environment jsdom
import { describe, expect, it } from 'vitest';
import type { Scenery } from '../../src/app/dynamicsPlayer';
import { FlowGridDriver, type FlowGridScreen } from '../../src/app/flowGridDriver';
import { FlowGridLayer } from '../../src/view/flowGridLayer';

/** The viewport's side: holds the animation tick so the test runs the frames itself. */
class Screen implements FlowGridScreen {
  tick: ((dt: number) => void) | null = null;
  drawingPlaneZ = 0.5;
  requestRender(): void {}
  setAnimation(tick: ((dt: number) => void) | null): void {
    this.tick = tick;
  }
}

const scenery2: Scenery = { dim: 2, a: 1, bounds: { min: [-2, -1], max: [2, 1] } };
const particle = { position: [0, 0], momentum: [1, 0], sigma: 0.5 };

describe('FlowGridDriver', () => {
  it('shows a fresh lattice, advects it while running, holds it after, hides it', () => {
    const root = document.createElement('div');
    const screen = new Screen();
    const layer = new FlowGridLayer();
    const driver = new FlowGridDriver(layer, screen, root);
    expect(root.dataset.flowGrid).toBe('hidden');
    driver.reset(scenery2);
    expect(root.dataset.flowGrid).toBe('shown');
    expect(layer.count).toBe(2 * 24 * (4 * 23));
    driver.setField([particle], scenery2);
    driver.setRunning(true);
    screen.tick!(0.05);
    const moved = Number(root.dataset.flowGridMoved);
    expect(moved).toBeGreaterThan(1e-3);
    driver.setRunning(false);
    expect(screen.tick).toBeNull();
    driver.reset(scenery2);
    expect(Number(root.dataset.flowGridMoved)).toBe(0);
    driver.hide();
    expect(root.dataset.flowGrid).toBe('hidden');
    expect(layer.count).toBe(0);
  });

  it('lays the 3D lattice on the drawing plane and holds still without a valid field', () => {
    const root = document.createElement('div');
    const screen = new Screen();
    const layer = new FlowGridLayer();
    const driver = new FlowGridDriver(layer, screen, root);
    const scenery3: Scenery = { dim: 3, a: 1, bounds: { min: [-1, -1, -1], max: [1, 1, 1] } };
    driver.reset(scenery3);
    const z = layer.object.geometry.getAttribute('position').getZ(0);
    expect(z).toBe(0.5);
    driver.setField([{ position: [0, 0], sigma: 0.5 }], scenery3); // unsolved: no momentum
    driver.setRunning(true);
    screen.tick!(0.05);
    expect(Number(root.dataset.flowGridMoved)).toBe(0);
  });
});
