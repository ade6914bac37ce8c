import { describe, expect, it } from 'vitest';
import { strokeTimeline } from '../../src/model/brushStroke';
import { statesAt } from '../../src/model/keyframes';

/** A straight stroke along +x at 2 units a second, sampled every 50 ms for 1 s. */
const line = Array.from({ length: 21 }, (_, k) => ({ t: 0.05 * k, position: [0.1 * k, 0] }));
const still = [{ id: 'p0', position: [0, 1], momentum: [1, 0], sigma: 0.5 }];

describe('strokeTimeline', () => {
  it('with b = 1 the momentum is the stroke velocity at every key', () => {
    const t = strokeTimeline(line, still, { blend: 1, sigma: 0.4, keyEvery: 0.1 });
    expect(t.keys).toHaveLength(11);
    for (const key of t.keys) {
      const brush = key.particles.find((p) => p.id === 'brush')!;
      expect(brush.momentum[0]).toBeCloseTo(2, 12);
      expect(brush.momentum[1]).toBeCloseTo(0, 12);
      expect(brush.position[0]).toBeCloseTo(2 * key.time, 12);
      expect(brush.sigma).toBe(0.4);
    }
  });

  it('with a small b the momentum lags toward the stroke velocity', () => {
    const t = strokeTimeline(line, still, { blend: 0.25, sigma: 0.4, keyEvery: 0.1, start: 3 });
    const p = t.keys.map((k) => k.particles.find((s) => s.id === 'brush')!.momentum[0]);
    expect(p[0]).toBeCloseTo(0.5, 12); // b v_0
    expect(p[1]).toBeCloseTo(0.75 * 0.5 + 0.25 * 2, 12);
    for (let k = 1; k < p.length; k++) expect(p[k]).toBeGreaterThan(p[k - 1]);
    expect(t.keys[0].time).toBe(3);
  });

  it('keeps the other particles still, and the keys are played through', () => {
    const t = strokeTimeline(line, still, { blend: 1, sigma: 0.4 });
    for (const key of t.keys) expect(key.particles.find((s) => s.id === 'p0')).toEqual(still[0]);
    const mid = statesAt(t, 0.5).find((s) => s.id === 'brush')!;
    expect(mid.position[0]).toBeCloseTo(1, 6);
  });

  it('refuses a stroke with no duration and a b out of range', () => {
    expect(() => strokeTimeline([line[0]], still, { blend: 1, sigma: 0.4 })).toThrow('drag');
    expect(() => strokeTimeline(line, still, { blend: 2, sigma: 0.4 })).toThrow('b must be');
  });
});
