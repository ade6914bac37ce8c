// @vitest-environment jsdom
import type { Object3D } from 'three';
import { describe, expect, it } from 'vitest';
import type { Polyline } from '../../src/api/types';
import { FlowViewSettings } from '../../src/model/flowViewSettings';
import { type FlowClock, FlowView } from '../../src/view/flowView';
import { FlowLegend } from '../../src/view/legend';
import { StreamlineLayer } from '../../src/view/streamlineLayer';

/** Frames and idle periods run by hand: the test is the page's clock. */
class ManualClock implements FlowClock {
  frames = new Map<number, (now: number) => void>();
  idles = new Map<number, (more: () => boolean) => void>();
  time = 0;
  private next = 1;
  now() {
    return this.time;
  }
  frame(work: (now: number) => void) {
    this.frames.set(this.next, work);
    return this.next++;
  }
  cancelFrame(handle: number) {
    this.frames.delete(handle);
  }
  idle(work: (more: () => boolean) => void) {
    this.idles.set(this.next, work);
    return this.next++;
  }
  cancelIdle(handle: number) {
    this.idles.delete(handle);
  }
  runFrame(now: number) {
    this.time = now;
    const due = [...this.frames.values()];
    this.frames.clear();
    for (const work of due) work(now);
  }
  runIdle() {
    while (this.idles.size > 0) {
      const due = [...this.idles.values()];
      this.idles.clear();
      for (const work of due) work(() => true);
    }
  }
}

function setUp(softwareRendering = false) {
  const root = document.createElement('div');
  const legendRoot = document.createElement('div');
  document.body.append(root, legendRoot);
  const layer = new StreamlineLayer();
  const added: Object3D[] = [];
  let renders = 0;
  const viewport = {
    streamlineLayer: layer,
    softwareRendering,
    addLayer: (object: Object3D) => added.push(object),
    setStreamlines: (lines: readonly Polyline[]) => layer.setLines(lines),
    prepareGestureDetail: () => undefined,
    requestRender: () => {
      renders += 1;
    },
  };
  const clock = new ManualClock();
  const settings = new FlowViewSettings(null);
  const legend = new FlowLegend(legendRoot);
  const flow = new FlowView(viewport, root, settings, legend, clock, document);
  return { root, legendRoot, layer, added, clock, settings, flow, renders: () => renders };
}

const sigma = 0.5;
const m = 0.25;
/** A 2D 1-jet spinning counter-clockwise: vorticity 16 m / sigma^2 at its centre. */
const spin = {
  particles: [{ position: [0, 0], sigma, momentum: [0, 0], mu: [[0, -m], [m, 0]] }],
  dim: 2 as const,
  a: 1,
  bounds: { min: [-1.5, -1.5], max: [1.5, 1.5] },
};
const circle = (r: number): Polyline => {
  const points = Array.from({ length: 33 }, (_, k) => {
    const t = (2 * Math.PI * k) / 32;
    return [r * Math.cos(t), r * Math.sin(t)];
  });
  return { points, speeds: points.map(() => 1) };
};

describe('FlowView', () => {
  it('moves the dashes with the injected clock, and holds them while a pointer is pressed', () => {
    const { root, layer, clock, settings, flow } = setUp();
    flow.setSolved(spin);
    flow.setStreamlines([circle(0.3), circle(0.8)]);
    expect(root.dataset.flowAnimating).toBe('true'); // on by default
    settings.set({ animate: false });
    expect(root.dataset.flowAnimating).toBe('false');
    expect(root.dataset.flowPaused).toBe('off');
    expect(clock.frames.size).toBe(0);
    settings.set({ animate: true });
    expect(root.dataset.flowAnimating).toBe('true');
    const phase = () => layer.material.uniforms.phase.value as number;
    const builds = layer.builds;
    clock.runFrame(1000);
    clock.runFrame(1100);
    const moved = phase();
    expect(moved).toBeGreaterThan(0);
    // a uniform only: the lines' buffers are not written again, nothing waits for idle time
    expect(layer.builds).toBe(builds);
    expect(clock.idles.size).toBe(0);
    root.dispatchEvent(new Event('pointerdown'));
    expect(root.dataset.flowAnimating).toBe('false');
    expect(root.dataset.flowPaused).toBe('gesture');
    expect(clock.frames.size).toBe(0); // no frame loop while the gesture is on
    clock.runFrame(5000);
    expect(phase()).toBe(moved);
    window.dispatchEvent(new Event('pointerup'));
    expect(root.dataset.flowAnimating).toBe('true');
    clock.runFrame(5100); // notes the time: no jump over the pause
    expect(phase()).toBe(moved);
    clock.runFrame(5200);
    expect(phase()).toBeGreaterThan(moved);
    expect(phase() - moved).toBeLessThan(0.1 * 0.6 * layer.material.uniforms.period.value + 1e-9);
  });

  it('draws the animation less often on a software rasteriser, the dashes as fast', () => {
    const phases = [false, true].map((software) => {
      const { root, layer, clock, flow, renders } = setUp(software);
      flow.setSolved(spin);
      flow.setStreamlines([circle(0.5)]);
      // a gesture there draws the slice's texels as cells, blended again on release
      root.dispatchEvent(new Event('pointerdown'));
      expect(flow.slice.filter).toBe(software ? 'nearest' : 'linear');
      window.dispatchEvent(new Event('pointerup'));
      expect(flow.slice.filter).toBe('linear');
      const before = renders();
      for (let t = 1000; t <= 2000; t += 16) clock.runFrame(t);
      const { period, phase } = layer.material.uniforms;
      return { drawn: renders() - before, phase: phase.value as number, period: period.value };
    });
    // a frame per 33 ms (every third of 16 ms) against one per 200 ms
    expect(phases[0].drawn).toBeGreaterThanOrEqual(3 * phases[1].drawn);
    expect(phases[1].drawn).toBeGreaterThanOrEqual(4);
    expect(phases[1].drawn).toBeLessThanOrEqual(5);
    // the same speed: apart by at most the motion of one software interval (0.6 periods per s)
    const apart = Math.abs(phases[0].phase - phases[1].phase);
    expect(apart).toBeLessThanOrEqual(0.2 * 0.6 * phases[0].period + 1e-9);
    expect(phases[1].phase).toBeGreaterThan(0);
  });

  it('holds the dashes on a page left alone, until a pointer moves or new lines come', () => {
    for (const software of [true, false]) {
      const { root, layer, clock, flow, renders } = setUp(software);
      const holdAfter = software ? 30_000 : 120_000;
      flow.setSolved(spin);
      flow.setStreamlines([circle(0.5)]); // a new picture at t = 0
      const phase = () => layer.material.uniforms.phase.value as number;
      let t = 0;
      const run = (until: number) => {
        for (; t <= until; t += 50) clock.runFrame(t);
      };
      run(holdAfter - 100);
      expect(root.dataset.flowAnimating).toBe('true');
      run(holdAfter + 100);
      expect(root.dataset.flowAnimating).toBe('false');
      expect(root.dataset.flowPaused).toBe('no input');
      expect(clock.frames.size).toBe(0); // no frame loop while held
      const held = phase();
      const drawn = renders();
      t = holdAfter + 60_000;
      clock.runFrame(t);
      expect(phase()).toBe(held);
      expect(renders()).toBe(drawn);
      // a pointer move takes it up, without a jump over the hold
      window.dispatchEvent(new Event('pointermove'));
      expect(root.dataset.flowAnimating).toBe('true');
      expect(root.dataset.flowPaused).toBe('');
      clock.runFrame(t);
      expect(phase()).toBe(held);
      t += 250;
      clock.runFrame(t);
      const period = layer.material.uniforms.period.value as number;
      // 250 ms at 0.6 periods a second, not the minute it was held
      expect((phase() - held + period) % period).toBeCloseTo(0.25 * 0.6 * period, 9);
      // left alone again it holds after the same time; a new set of lines takes it up too
      run(t + holdAfter + 100);
      expect(root.dataset.flowPaused).toBe('no input');
      flow.setStreamlines([circle(0.4)]);
      expect(root.dataset.flowAnimating).toBe('true');
      // a key press counts as someone at the page
      run(t + holdAfter - 100);
      expect(root.dataset.flowAnimating).toBe('true');
      clock.time = t;
      window.dispatchEvent(new KeyboardEvent('keydown', { key: 'a' }));
      run(t + holdAfter - 100);
      expect(root.dataset.flowAnimating).toBe('true');
      run(t + 200);
      expect(root.dataset.flowPaused).toBe('no input');
    }
  });

  it('colours the lines by signed vorticity and shows its range in the legend', () => {
    const { root, legendRoot, layer, settings, flow } = setUp();
    flow.setSolved(spin);
    const lines = [circle(0.1), circle(0.9)];
    flow.setStreamlines(lines);
    expect(root.dataset.flowColoring).toBe('speed');
    settings.set({ coloring: 'vorticity' });
    expect(root.dataset.flowColoring).toBe('vorticity');
    const [lo, hi] = root.dataset.flowLineRange!.split(',').map(Number);
    expect(lo).toBe(-hi);
    expect(hi).toBeGreaterThan(0);
    expect(hi).toBeLessThanOrEqual((16 * m) / sigma ** 2);
    const row = legendRoot.querySelector<HTMLElement>('[data-legend="lines"]')!;
    expect(row.hidden).toBe(false);
    expect(row.dataset.scalar).toBe('vorticity ω');
    // the inner circle spins counter-clockwise (positive: the red end), the outer one less so
    const colors = layer.object.geometry.getAttribute('color').array as Float32Array;
    expect(colors[0]).toBeGreaterThan(colors[2]);
  });

  it('fills the vorticity slice in idle time, the analytic value at the centre', () => {
    const { root, added, clock, settings, flow } = setUp();
    flow.setSolved(spin);
    flow.setStreamlines([circle(0.5)]);
    settings.set({ slice: 'vorticity' });
    expect(root.dataset.flowSlice).toBe('off'); // nothing drawn before an idle period
    clock.runIdle();
    expect(root.dataset.flowSlice).toBe('vorticity');
    const centre = Number(root.dataset.flowSliceCentre);
    expect(centre).toBeCloseTo((16 * m) / sigma ** 2, 1);
    expect(added.find((o) => o.name === 'scalar slice')?.visible).toBe(true);
    // a new solve while a pointer is pressed: filled only once it is released
    root.dispatchEvent(new Event('pointerdown'));
    expect(flow.slice.filter).toBe('linear'); // cells only on a software rasteriser
    flow.setSolved({ ...spin, particles: [{ ...spin.particles[0], position: [0.4, 0] }] });
    expect(clock.idles.size).toBe(0);
    window.dispatchEvent(new Event('pointerup'));
    clock.runIdle();
    expect(Number(root.dataset.flowSliceCentre)).toBeLessThan(centre / 2);
    settings.set({ slice: 'off' });
    expect(root.dataset.flowSlice).toBe('off');
    expect(added.find((o) => o.name === 'scalar slice')?.visible).toBe(false);
  });

  it('evaluates each line once across the batches of a set and its final copy', () => {
    const { settings, flow } = setUp();
    flow.setSolved(spin);
    settings.set({ coloring: 'vorticity' });
    const first = [circle(0.2), circle(0.4)];
    flow.setStreamlines(first);
    expect(flow.evaluatedVertices).toBe(66);
    // the next batch: the set so far, old lines and new; then the final set as a copy
    const more = [...first, circle(0.6)];
    flow.setStreamlines(more);
    flow.setStreamlines([...more]);
    expect(flow.evaluatedVertices).toBe(99);
    // a new field is evaluated afresh
    flow.setSolved({ ...spin, particles: [{ ...spin.particles[0], position: [0.1, 0] }] });
    flow.setStreamlines([...more]);
    expect(flow.evaluatedVertices).toBe(198);
  });

  it('colours lines coarsely while dragging, in full in idle time after the release', () => {
    // across the spin: the vorticity varies along each line
    const across = (y: number): Polyline => {
      const points = Array.from({ length: 33 }, (_, k) => [-1.4 + (2.8 * k) / 32, y]);
      return { points, speeds: points.map(() => 1) };
    };
    const many = Array.from({ length: 400 }, (_, k) => across(-1.4 + (2.8 * k) / 399));
    const vertices = 400 * 33;
    const rest = setUp();
    rest.flow.setSolved(spin);
    rest.settings.set({ coloring: 'vorticity' });
    rest.flow.setStreamlines(many);
    expect(rest.flow.evaluatedVertices).toBe(vertices);
    const colorsOf = (layer: StreamlineLayer) =>
      Array.from(layer.object.geometry.getAttribute('color').array as Float32Array);
    const sharp = colorsOf(rest.layer);

    const { root, layer, clock, settings, flow } = setUp();
    flow.setSolved(spin);
    settings.set({ coloring: 'vorticity' });
    root.dispatchEvent(new Event('pointerdown'));
    flow.setStreamlines(many);
    expect(flow.evaluatedVertices).toBeLessThan(vertices / 3);
    expect(colorsOf(layer)).not.toEqual(sharp);
    clock.runIdle();
    expect(flow.evaluatedVertices).toBeLessThan(vertices / 3); // nothing while it is pressed
    window.dispatchEvent(new Event('pointerup'));
    clock.runIdle();
    expect(colorsOf(layer)).toEqual(sharp);
    expect(root.dataset.flowLineRange).toBe(rest.root.dataset.flowLineRange);

    // ten times the lines: the drag's share leaves each one point, at its middle
    const drag = setUp();
    drag.flow.setSolved(spin);
    drag.settings.set({ coloring: 'vorticity' });
    drag.root.dispatchEvent(new Event('pointerdown'));
    drag.flow.setStreamlines(Array.from({ length: 4000 }, (_, k) => across(-1.4 + k / 1429)));
    expect(drag.flow.evaluatedVertices).toBe(4000);
    window.dispatchEvent(new Event('pointerup'));
  });
});
