import { describe, expect, it } from 'vitest';
import {
  DashAnimation,
  DashPacing,
  GPU_PACING,
  SOFTWARE_PACING,
} from '../../src/model/dashAnimation';

describe('DashAnimation', () => {
  it('advances its phase by rate x period per second of the injected clock', () => {
    const dashes = new DashAnimation({ period: 0.5, rate: 0.6 });
    expect(dashes.frame(1000)).toBe(false); // the first frame only notes the time
    expect(dashes.phase).toBe(0);
    expect(dashes.frame(1050)).toBe(true);
    expect(dashes.phase).toBeCloseTo(0.05 * 0.6 * 0.5, 12);
    dashes.frame(1100);
    expect(dashes.phase).toBeCloseTo(0.1 * 0.6 * 0.5, 12);
  });

  it('wraps the phase within one period', () => {
    const dashes = new DashAnimation({ period: 0.2, rate: 4, maxStep: 1 });
    dashes.frame(0);
    for (let t = 100; t <= 1000; t += 100) dashes.frame(t);
    // 1 s at 4 periods per second: whole periods, back at 0
    expect(dashes.phase).toBeLessThan(0.2);
    expect(Math.min(dashes.phase, 0.2 - dashes.phase)).toBeCloseTo(0, 9);
  });

  it('stands still while paused and takes up again without a jump', () => {
    const dashes = new DashAnimation({ period: 1, rate: 1 });
    dashes.frame(0);
    dashes.frame(50);
    const before = dashes.phase;
    dashes.setPaused('gesture', true);
    expect(dashes.running).toBe(false);
    expect(dashes.pausedFor).toEqual(['gesture']);
    expect(dashes.frame(5000)).toBe(false);
    expect(dashes.phase).toBe(before);
    dashes.setPaused('hidden', true);
    dashes.setPaused('gesture', false);
    expect(dashes.frame(6000)).toBe(false); // still hidden
    dashes.setPaused('hidden', false);
    expect(dashes.frame(9000)).toBe(false); // the first frame after the pause notes the time
    expect(dashes.phase).toBe(before);
    dashes.frame(9050);
    expect(dashes.phase).toBeCloseTo(before + 0.05, 12);
  });

  it('counts a stall as maxStep at most', () => {
    const dashes = new DashAnimation({ period: 1, rate: 1, maxStep: 0.1 });
    dashes.frame(0);
    dashes.frame(3000);
    expect(dashes.phase).toBeCloseTo(0.1, 12);
  });

  it('refuses a period that is not positive', () => {
    expect(() => new DashAnimation({ period: 0 })).toThrow(/period must be > 0, got 0/);
  });
});

describe('DashPacing', () => {
  const rules = { intervalMs: 200, holdAfterMs: 30_000 };

  it('draws at most one frame per interval of the injected clock', () => {
    const pacing = new DashPacing(rules, 0);
    const drawn: number[] = [];
    for (let t = 0; t <= 1000; t += 16) if (pacing.frame(t) === 'draw') drawn.push(t);
    expect(drawn.length).toBe(5);
    for (let k = 1; k < drawn.length; k++)
      expect(drawn[k] - drawn[k - 1]).toBeGreaterThanOrEqual(200);
    expect(drawn[0]).toBe(0);
  });

  it('holds once left alone for holdAfterMs, and starts over at the next touch', () => {
    const pacing = new DashPacing(rules, 1000);
    expect(pacing.frame(30_999)).toBe('draw');
    expect(pacing.holding(30_999)).toBe(false);
    expect(pacing.frame(31_000)).toBe('hold');
    expect(pacing.frame(90_000)).toBe('hold');
    pacing.touched(90_000);
    expect(pacing.frame(90_000)).toBe('draw');
    expect(pacing.frame(90_100)).toBe('skip');
    expect(pacing.frame(119_999)).toBe('draw');
    expect(pacing.frame(120_000)).toBe('hold');
  });

  it('keeps the latest touch when an older time comes late', () => {
    const pacing = new DashPacing(rules, 0);
    pacing.touched(20_000);
    pacing.touched(5_000);
    expect(pacing.holding(49_999)).toBe(false);
    expect(pacing.holding(50_000)).toBe(true);
  });

  it('on a software rasteriser: fewer frames and an earlier hold than with a GPU', () => {
    expect(SOFTWARE_PACING.intervalMs).toBeGreaterThan(GPU_PACING.intervalMs);
    expect(SOFTWARE_PACING.holdAfterMs).toBeLessThanOrEqual(GPU_PACING.holdAfterMs);
    // still motion: at least 5 frames a second
    expect(SOFTWARE_PACING.intervalMs).toBeLessThanOrEqual(200);
  });

  it('refuses rules that cannot pace', () => {
    expect(() => new DashPacing({ intervalMs: -1, holdAfterMs: 1 }, 0)).toThrow(/intervalMs/);
    expect(() => new DashPacing({ intervalMs: 1, holdAfterMs: 0 }, 0)).toThrow(/holdAfterMs/);
  });
});
