import { describe, expect, it } from 'vitest';
import { SmokePreview, type SmokeTarget } from '../../src/app/smokePreview';
import type { SmokeImage } from '../../src/view/smokeLayer';

/** Records what the preview asks the viewport for. */
class ViewRecorder implements SmokeTarget {
  image: SmokeImage | null = null;
  tick: (() => void) | null = null;
  draws = 0;
  setSmoke(image: SmokeImage | null): void {
    this.image = image;
    this.draws += 1;
  }
  setAnimation(tick: (() => void) | null): void {
    this.tick = tick;
  }
}

const BOX = { min: [-3, -2], max: [3, 2] };
/** One particle pushing +x (the field of the editor's default particle). */
const WIND = {
  dim: 2 as const,
  a: 1,
  bounds: BOX,
  particles: [{ position: [0, 0], sigma: 2, momentum: [1, 0] }],
};

function setup() {
  let now = 1000;
  const view = new ViewRecorder();
  const smoke = new SmokePreview(view, { now: () => now, resolution: 96, resolution3d: 24 });
  smoke.setScene(2, BOX);
  smoke.setSolved(WIND);
  return { view, smoke, advance: (ms: number) => (now += ms) };
}

describe('SmokePreview', () => {
  it('on: draws and plays; off: hides and stops the loop', () => {
    const { view, smoke } = setup();
    expect(smoke.state.enabled).toBe(false);
    smoke.setEnabled(true);
    expect(smoke.state).toMatchObject({ enabled: true, playing: true });
    expect(view.image).not.toBeNull();
    expect(view.tick).not.toBeNull();
    smoke.setEnabled(false);
    expect(smoke.state).toMatchObject({ enabled: false, playing: false });
    expect(view.image).toBeNull();
    expect(view.tick).toBeNull();
  });

  it('a puff is carried along the flow at real time, capped per frame', () => {
    const { view, smoke, advance } = setup();
    smoke.puff([-1, 0]);
    const start = smoke.state.centroid!;
    view.tick!(); // the first frame after play: 1/60 s
    advance(1000 / 30);
    view.tick!();
    const t1 = smoke.state.time;
    advance(5000); // a hidden tab: one frame still advances 50 ms at most
    view.tick!();
    const t2 = smoke.state.time;
    expect(smoke.state.steps).toBe(3);
    // field time = real time x the box-crossing scale (the same one for every frame)
    const scale = t1 / (1 / 60 + 1 / 30);
    expect(t2 - t1).toBeCloseTo(0.05 * scale, 10);
    const end = smoke.state.centroid!;
    expect(end[0]).toBeGreaterThan(start[0]);
    expect(Math.abs(end[1] - start[1])).toBeLessThan(0.05);
    // a puff of peak 1 and radius 3 % of the box (0.18); the divergence-free flow keeps its mass
    // up to the interpolation error
    expect(Math.abs(smoke.state.total / (2 * Math.PI * 0.18 ** 2) - 1)).toBeLessThan(0.01);
  });

  it('paused: ticks do nothing and the loop is off; reset clears', () => {
    const { view, smoke } = setup();
    smoke.puff();
    const tick = view.tick!;
    smoke.togglePlay();
    expect(smoke.state.playing).toBe(false);
    expect(view.tick).toBeNull();
    tick();
    expect(smoke.state.steps).toBe(0);
    expect(smoke.state.centroid).toEqual([expect.closeTo(0, 6), expect.closeTo(0, 6)]);
    smoke.reset();
    expect(smoke.state.total).toBe(0);
    expect(view.image).not.toBeNull();
  });

  it('the emitter adds one puff mass per second of field time, at the last puff', () => {
    const { view, smoke, advance } = setup();
    smoke.setSolved(null); // still air
    smoke.puff([1, 1]);
    smoke.reset();
    smoke.setEmitterEnabled(true);
    for (let k = 0; k < 10; k++) {
      advance(20);
      view.tick!();
    }
    const puffMass = 2 * Math.PI * 0.18 ** 2;
    expect(smoke.state.total).toBeCloseTo(puffMass * smoke.state.time, 4);
    const [cx, cy] = smoke.state.centroid!;
    expect([cx, cy].map((x) => Math.round(x * 10) / 10)).toEqual([1, 1]);
  });

  it('a new box starts an empty grid; a 3D scene a 3D grid that carries puffs', () => {
    const { view, smoke, advance } = setup();
    smoke.puff();
    smoke.setScene(2, { min: [0, 0], max: [1, 1] });
    expect(smoke.state).toMatchObject({ enabled: true, total: 0 });
    const box3 = { min: [-1, -1, -1], max: [1, 1, 1] };
    smoke.setScene(3, box3);
    expect(smoke.state).toMatchObject({ available: true, dim: 3, enabled: true, total: 0 });
    expect(view.image?.nz).toBeGreaterThan(1);
    // a 2D point is not a place in a 3D box
    expect(smoke.puff([0, 0])).toBe(false);
    smoke.setSolved({
      dim: 3,
      a: 1,
      bounds: box3,
      particles: [{ position: [0, 0, 0], sigma: 2, momentum: [0, 1, 0] }],
    });
    expect(smoke.puff([0, -0.5, 0])).toBe(true);
    const start = smoke.state.centroid!;
    expect(start).toHaveLength(3);
    for (let k = 0; k < 5; k++) {
      advance(30);
      view.tick!();
    }
    const end = smoke.state.centroid!;
    expect(end[1]).toBeGreaterThan(start[1]);
    expect(Math.abs(end[0] - start[0])).toBeLessThan(0.05);
  });
});
