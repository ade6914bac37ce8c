import { describe, expect, it } from 'vitest';
import { arrowGridPoints, sampleArrows, type ArrowSamples } from '../../src/model/arrowGrid';
import { JetField } from '../../src/model/jetField';
import { FieldOverlay, type OverlayTarget } from '../../src/view/fieldOverlay';

describe('arrow grid', () => {
  it('puts square cells over the box, centres inside it', () => {
    const { points, nx, ny, cell } = arrowGridPoints({ min: [-3, -2], max: [3, 2] }, 12);
    expect([nx, ny, cell]).toEqual([12, 8, 0.5]);
    expect(Array.from(points.subarray(0, 3))).toEqual([-2.75, -1.75, 0]);
    for (let k = 0; k < nx * ny; k++) {
      expect(Math.abs(points[3 * k])).toBeLessThan(3);
      expect(Math.abs(points[3 * k + 1])).toBeLessThan(2);
    }
  });

  it('3D: samples on the slice z = planeZ, the fastest arrow filling `fill` of a cell', () => {
    const field = new JetField([{ position: [0, 0, 1], sigma: 1, momentum: [1, 0, 0] }], {
      dim: 3,
      a: 1,
    });
    const s = sampleArrows(field, {
      bounds: { min: [-2, -2, -2], max: [2, 2, 2] },
      along: 8,
      planeZ: 1,
      fill: 0.8,
    });
    expect(s.count).toBe(64);
    for (let k = 0; k < s.count; k++) expect(s.positions[3 * k + 2]).toBe(1);
    expect(s.maxSpeed * s.lengthPerSpeed).toBeCloseTo(0.8 * s.cell, 6);
    const k = 27; // a centre cell (-0.25, -0.25)
    const u = field.velocityAt([s.positions[3 * k], s.positions[3 * k + 1], 1]);
    expect(s.vectors[3 * k]).toBeCloseTo(u[0], 6);
  });
});

class RecordingTarget implements OverlayTarget {
  arrows: ArrowSamples | null = null;
  arrowCalls = 0;
  tracers: Float64Array | null = null;
  tick: ((dt: number) => void) | null = null;
  setArrows(samples: ArrowSamples | null) {
    this.arrows = samples;
    this.arrowCalls += 1;
  }
  setTracers(points: Float64Array | null) {
    this.tracers = points;
  }
  setAnimation(tick: ((dt: number) => void) | null) {
    this.tick = tick;
  }
}

const solved = (momentum: [number, number]) => ({
  particles: [{ position: [0, 0] as [number, number], sigma: 0.8, momentum }],
  dim: 2 as const,
  a: 1,
  bounds: { min: [-2, -2], max: [2, 2] },
});

describe('FieldOverlay', () => {
  it('samples arrows once per solve or toggle, never per animation frame', () => {
    const target = new RecordingTarget();
    const overlay = new FieldOverlay(target, { along: 8, tracers2D: 10 });
    overlay.setSolved(solved([1, 0]));
    expect(target.arrows).toBeNull();
    overlay.setArrowsEnabled(true);
    expect(target.arrows!.count).toBe(64);
    const builds = overlay.stats.arrowBuilds;
    overlay.setTracersEnabled(true);
    for (let k = 0; k < 5; k++) target.tick!(1 / 60);
    expect(overlay.stats.arrowBuilds).toBe(builds + 1); // the toggle, not the frames
    expect(overlay.stats.tracerSteps).toBe(5);
    overlay.setSolved(solved([0, 1]));
    expect(overlay.stats.arrowBuilds).toBe(builds + 2);
    const k = 27;
    expect(overlay.arrow(k)![4]).toBeGreaterThan(0); // now pointing up
  });

  it('animates only while tracers are on and there is a field; the dots move', () => {
    const target = new RecordingTarget();
    const overlay = new FieldOverlay(target, { tracers2D: 20 });
    overlay.setTracersEnabled(true);
    expect(target.tick).toBeNull(); // nothing solved yet
    overlay.setSolved(solved([1, 0]));
    expect(target.tick).not.toBeNull();
    const before = overlay.tracerPositions();
    target.tick!(1 / 30);
    expect(overlay.tracerPositions()).not.toEqual(before);
    expect(target.tracers!.length).toBe(40);
    overlay.setSolved(null);
    expect(target.tick).toBeNull();
    expect(target.tracers).toBeNull();
    overlay.setSolved(solved([1, 0]));
    overlay.setTracersEnabled(false);
    expect(target.tick).toBeNull();
    expect(overlay.stats.tracers).toBe(0);
  });

  it('builds the evaluator only while an overlay is on: the solves of a drag with both off build ' +
      'none', () => {
    const target = new RecordingTarget();
    const overlay = new FieldOverlay(target, { along: 8 });
    for (const m of [
      [1, 0],
      [0, 1],
      [1, 1],
    ] as const)
      overlay.setSolved(solved([m[0], m[1]]));
    expect(overlay.stats.fieldBuilds).toBe(0);
    overlay.setArrowsEnabled(true);
    expect(overlay.stats.fieldBuilds).toBe(1);
    overlay.setTracersEnabled(true); // the same solve: the same evaluator
    expect(overlay.stats.fieldBuilds).toBe(1);
    overlay.setSolved(solved([0, 1]));
    expect(overlay.stats.fieldBuilds).toBe(2);
    expect(overlay.arrow(27)![4]).toBeGreaterThan(0); // sampled from the new solve
    overlay.setArrowsEnabled(false);
    overlay.setTracersEnabled(false);
    overlay.setSolved(solved([1, 0]));
    expect(overlay.stats.fieldBuilds).toBe(2);
  });

  it('slows the animation so the fastest flow crosses a quarter of the box per second', () => {
    const target = new RecordingTarget();
    const overlay = new FieldOverlay(target);
    overlay.setSolved(solved([40, 0]));
    overlay.setArrowsEnabled(true);
    expect(overlay.stats.maxSpeed).toBeCloseTo(40, 6); // at the particle: K(0) = I
    expect(overlay.stats.timeScale).toBeCloseTo((0.25 * 4) / 40, 9);
  });
});
