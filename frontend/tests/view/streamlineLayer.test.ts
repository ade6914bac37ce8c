import type { BufferAttribute } from 'three';
import { describe, expect, it } from 'vitest';
import type { Polyline } from '../../src/api/types';
import { StreamlineLayer } from '../../src/view/streamlineLayer';

const circle = (n: number, r: number): Polyline => ({
  points: Array.from({ length: n }, (_, k) => [
    r * Math.cos((2 * Math.PI * k) / n),
    r * Math.sin((2 * Math.PI * k) / n),
  ]),
  speeds: Array.from({ length: n }, () => r),
});

describe('StreamlineLayer', () => {
  it('rewrites its buffers in place while sets fit, draws only the used range, and grows when ' +
      'one ' +
      'does not', () => {
    const layer = new StreamlineLayer();
    const geometry = () => layer.object.geometry;
    layer.setLines([circle(50, 1), circle(40, 2)]);
    expect(layer.allocations).toBe(1);
    const first = geometry();
    const position = first.getAttribute('position') as BufferAttribute;
    expect(first.drawRange.count).toBe(2 * (49 + 39));

    // a drag: many smaller or equal sets, no new buffers
    for (let k = 0; k < 20; k++) {
      const stats = layer.setLines([circle(30 + k, 1)]);
      expect(stats.segmentCount).toBe(29 + k);
      expect(geometry()).toBe(first);
      expect(geometry().getAttribute('position')).toBe(position);
      expect(geometry().drawRange.count).toBe(2 * (29 + k));
      expect(position.updateRanges).toEqual([{ start: 0, count: 6 * (29 + k) }]);
      expect(position.array[0]).toBeCloseTo(1, 6); // the first point of the new set is written
    }
    expect(layer.allocations).toBe(1);

    // none: nothing drawn, buffers kept
    layer.setLines([]);
    expect(geometry().drawRange.count).toBe(0);
    expect(layer.allocations).toBe(1);

    // far more than the room: a new, bigger geometry
    const big = Array.from({ length: 40 }, (_, k) => circle(100, 1 + k / 10));
    layer.setLines(big);
    expect(layer.allocations).toBe(2);
    expect(geometry()).not.toBe(first);
    expect(geometry().drawRange.count).toBe(2 * 40 * 99);
    expect(geometry().getAttribute('position').array.length).toBeGreaterThanOrEqual(6 * 40 * 99);
    layer.dispose();
  });

  it('draws the lines simplified while a detail is set and every vertex again when it is ' +
      'cleared', () => {
    const layer = new StreamlineLayer();
    const lines = [circle(400, 1), circle(300, 2)];
    const full = layer.setLines(lines);
    expect(full.segmentCount).toBe(399 + 299);
    const coarse = layer.setDetail({ tolerance: 1e-2, speedFraction: 0.01 });
    expect(coarse.vertexCount).toBe(700);
    expect(coarse.segmentCount).toBeLessThan(full.segmentCount / 4);
    expect(layer.object.geometry.drawRange.count).toBe(2 * coarse.segmentCount);
    // the same detail again: nothing rebuilt (the upload range is the coarse one still)
    const position = layer.object.geometry.getAttribute('position') as BufferAttribute;
    position.clearUpdateRanges();
    expect(layer.setDetail({ tolerance: 1e-2, speedFraction: 0.01 })).toBe(coarse);
    expect(position.updateRanges).toEqual([]);
    // new lines while the detail is set are drawn simplified too
    expect(layer.setLines([circle(400, 1)]).segmentCount).toBeLessThan(100);
    // cleared: every segment of the lines now shown
    expect(layer.setDetail(null).segmentCount).toBe(399);
    expect(layer.allocations).toBe(2); // the sharp set's buffers and the simplified set's
    layer.dispose();
  });

  it('switches between the sharp and the simplified set of unchanged lines without writing ' +
      'either ' +
      'again', () => {
    const layer = new StreamlineLayer();
    const detail = { tolerance: 1e-2, speedFraction: 0.01 };
    const full = layer.setLines([circle(400, 1), circle(300, 2)]);
    const sharp = layer.object.geometry;
    const sharpPosition = sharp.getAttribute('position') as BufferAttribute;
    // prepared while idle: built, not drawn
    layer.prepareDetail(detail);
    expect(layer.object.geometry).toBe(sharp);
    expect(layer.current).toBe(full);
    const allocations = layer.allocations;
    const builds = layer.builds;
    expect(builds).toBe(2);
    // a gesture: the prepared set is drawn as it is (no upload asked)
    const coarse = layer.setDetail({ ...detail });
    const simplified = layer.object.geometry;
    expect(simplified).not.toBe(sharp);
    expect(coarse.segmentCount).toBeLessThan(full.segmentCount / 4);
    const simplifiedPosition = simplified.getAttribute('position') as BufferAttribute;
    simplifiedPosition.clearUpdateRanges();
    sharpPosition.clearUpdateRanges();
    layer.prepareDetail(detail); // drawn at that detail already: nothing
    expect(simplifiedPosition.updateRanges).toEqual([]);
    // the release: the sharp set again, untouched since
    expect(layer.setDetail(null)).toBe(full);
    expect(layer.object.geometry).toBe(sharp);
    expect(sharpPosition.updateRanges).toEqual([]);
    expect(sharp.drawRange.count).toBe(2 * full.segmentCount);
    // the same gesture again: the simplified set still holds these lines
    expect(layer.setDetail(detail)).toBe(coarse);
    expect(simplifiedPosition.updateRanges).toEqual([]);
    expect(layer.allocations).toBe(allocations);
    expect(layer.builds).toBe(builds);
    // new lines: the drawn set is rebuilt, and the other one is not trusted for them
    layer.setDetail(null);
    const fresh = layer.setLines([circle(200, 1)]);
    expect(fresh.segmentCount).toBe(199);
    expect(layer.setDetail(detail).vertexCount).toBe(200);
    layer.dispose();
  });

  it('takes a new segment budget as a new detail: the set is thinned to it, and drawn whole ' +
      'again ' +
      'without one', () => {
    const layer = new StreamlineLayer();
    const lines = Array.from({ length: 6 }, (_, j) => circle(100, 1 + j));
    layer.setLines(lines);
    const detail = { tolerance: 1e-2, speedFraction: 0.01 };
    const whole = layer.setDetail(detail);
    expect(whole.stride).toBe(1);
    const builds = layer.builds;
    const thinned = layer.setDetail({
      ...detail,
      segmentBudget: Math.floor(whole.segmentCount / 2),
    });
    expect(layer.builds).toBe(builds + 1);
    expect(thinned.stride).toBeGreaterThan(1);
    expect(thinned.segmentCount).toBeLessThanOrEqual(whole.segmentCount / 2);
    expect(layer.object.geometry.drawRange.count).toBe(2 * thinned.segmentCount);
    expect(layer.setDetail(detail)).toMatchObject({ stride: 1, segmentCount: whole.segmentCount });
    layer.dispose();
  });
});

describe('StreamlineLayer colouring and arcs', () => {
  const colorOf = (layer: StreamlineLayer) =>
    Array.from((layer.object.geometry.getAttribute('color') as BufferAttribute).array.slice(0, 3));

  it('takes a colouring given before its lines in one build, and keeps it for the same set', () => {
    const layer = new StreamlineLayer();
    const lines = [circle(20, 1)];
    const values = new Float32Array(20).fill(-1);
    layer.setColoring(lines, { values, range: [-1, 1], ramp: 'diverging' });
    const builds = layer.builds;
    layer.setLines(lines);
    expect(layer.builds).toBe(builds + 1);
    const colored = colorOf(layer);
    // the diverging ramp's blue end, not the speed ramp
    expect(colored[2]).toBeGreaterThan(colored[0]);
    layer.setLines(lines);
    expect(colorOf(layer)).toEqual(colored);
    // a new set goes back to speed until it is given a colouring
    layer.setLines([circle(20, 1)]);
    expect(colorOf(layer)).not.toEqual(colored);
  });

  it('writes the arc length along each line, from 0 at its first vertex', () => {
    const layer = new StreamlineLayer();
    layer.setLines([
      { points: [[0, 0], [3, 4], [3, 5]], speeds: [1, 1, 1] },
      { points: [[9, 9], [9, 10]], speeds: [1, 1] },
    ]);
    const arcs = (layer.object.geometry.getAttribute('arc') as BufferAttribute).array;
    // segment vertices: (0, 5), (5, 6), then the second line (0, 1)
    expect(Array.from(arcs.slice(0, 6))).toEqual([0, 5, 5, 6, 0, 1]);
  });
});
