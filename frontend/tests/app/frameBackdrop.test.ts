import { describe, expect, it } from 'vitest';
import { type BackdropTarget, FrameBackdrop } from '../../src/app/frameBackdrop';
import type { SimulationFrame } from '../../src/model/simulationFrame';
import type { TimerLike } from '../../src/model/timers';
import type { DensityImage } from '../../src/view/densityLayer';

/** Records what the backdrop asks the viewport to draw. */
class ViewRecorder implements BackdropTarget {
  image: DensityImage | null = null;
  setBackdrop(image: DensityImage | null): void {
    this.image = image;
  }
}

/** Timers run by hand: `fire()` runs what is due (the rest pass). */
class ManualTimers implements TimerLike {
  private next = 1;
  readonly pending = new Map<number, () => void>();
  setTimeout(callback: () => void, _ms: number): unknown {
    const id = this.next++;
    this.pending.set(id, callback);
    return id;
  }
  clearTimeout(handle: unknown): void {
    this.pending.delete(handle as number);
  }
  fire(): void {
    const due = [...this.pending.values()];
    this.pending.clear();
    for (const callback of due) callback();
  }
}

const BOX = { min: [-2, -2], max: [2, 2] };

/** A 2D frame: a blob of density at (-1, 0) on 64 x 64 cells. */
function blobFrame(): SimulationFrame {
  const n = 64;
  const data = new Float32Array(n * n);
  for (let j = 0; j < n; j++)
    for (let i = 0; i < n; i++) {
      const x = -2 + ((i + 0.5) * 4) / n;
      const y = -2 + ((j + 0.5) * 4) / n;
      data[j * n + i] = Math.exp(-((x + 1) ** 2 + y ** 2) / (2 * 0.2 ** 2));
    }
  return {
    dim: 2,
    resolution: [n, n],
    hasVelocity: false,
    scalars: ['density'],
    shown: 'density',
    grid: { dim: 2, shape: [n, n, 1], min: BOX.min, max: BOX.max, data },
  };
}

/** A near-uniform wind +x (one 0-jet with a huge sigma). */
const WIND = {
  dim: 2 as const,
  a: 1,
  bounds: BOX,
  particles: [{ position: [0, 0], sigma: 1e4, momentum: [0.5, 0] }],
};

function setup() {
  const view = new ViewRecorder();
  const timers = new ManualTimers();
  const backdrop = new FrameBackdrop(view, { timers, now: () => 0 });
  return { view, timers, backdrop };
}

describe('FrameBackdrop', () => {
  it('draws a coarse pass at once and the full one at rest; T moves the blob by u T', () => {
    const { view, timers, backdrop } = setup();
    backdrop.setSolved(WIND);
    backdrop.load(blobFrame(), 'blob.npz');
    expect(backdrop.state).toMatchObject({ loaded: true, quality: 'coarse', builds: 1 });
    expect(view.image?.nx).toBe(64);
    timers.fire();
    expect(backdrop.state).toMatchObject({ quality: 'full', builds: 2, time: 1 });
    expect(backdrop.state.centroid![0]).toBeCloseTo(-1 + 0.5, 1);
    backdrop.setTime(2);
    expect(backdrop.state.quality).toBe('coarse');
    timers.fire();
    expect(backdrop.state.centroid![0]).toBeCloseTo(-1 + 1, 1);
    expect(backdrop.state.maxDisplacement).toBeCloseTo(1, 3);
    expect(Math.abs(backdrop.state.massChange)).toBeLessThan(1e-3);
  });

  it('edits streaming in keep it coarse; only the last one gets the full pass', () => {
    const { timers, backdrop } = setup();
    backdrop.load(blobFrame(), 'blob.npz');
    timers.fire();
    for (let k = 0; k < 5; k++) backdrop.setSolved(WIND);
    expect(backdrop.state.quality).toBe('coarse');
    expect(timers.pending.size).toBe(1);
    timers.fire();
    expect(backdrop.state.quality).toBe('full');
  });

  it('Before shows the frame as loaded; clear hides it', () => {
    const { view, timers, backdrop } = setup();
    backdrop.setSolved(WIND);
    backdrop.load(blobFrame(), 'blob.npz');
    timers.fire();
    const moved = backdrop.state.centroid![0];
    backdrop.setBefore(true);
    expect(backdrop.state.centroid![0]).toBeCloseTo(-1, 2);
    backdrop.setBefore(false);
    expect(backdrop.state.centroid![0]).toBeCloseTo(moved, 9);
    backdrop.clear();
    expect(backdrop.state).toMatchObject({ loaded: false, quality: 'none', centroid: null });
    expect(view.image).toBeNull();
    expect(timers.pending.size).toBe(0);
  });

  it('a scene of another dimension leaves the frame as loaded, saying why', () => {
    const { timers, backdrop } = setup();
    backdrop.setSolved({ ...WIND, dim: 3, particles: [] });
    backdrop.load(blobFrame(), 'blob.npz');
    timers.fire();
    expect(backdrop.state.note).toMatch(/2D and the scene 3D/);
    expect(backdrop.state.maxDisplacement).toBe(0);
    expect(() => backdrop.setTime(Number.NaN)).toThrow(/T must be/);
  });
});
