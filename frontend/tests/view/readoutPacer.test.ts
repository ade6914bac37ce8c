import { describe, expect, it } from 'vitest';
import { type PacerClock, ReadoutPacer } from '../../src/view/readoutPacer';

/** A hand-driven clock: `advance` runs the timers that fall due. */
function fakeClock() {
  let now = 1000;
  let next = 1;
  const timers = new Map<number, { at: number; callback: () => void }>();
  const clock: PacerClock = {
    now: () => now,
    setTimeout: (callback, ms) => {
      timers.set(next, { at: now + ms, callback });
      return next++;
    },
    clearTimeout: (handle) => void timers.delete(handle as number),
  };
  const advance = (ms: number) => {
    now += ms;
    for (const [id, t] of [...timers].sort((a, b) => a[1].at - b[1].at)) {
      if (t.at > now) continue;
      timers.delete(id);
      t.callback();
    }
  };
  return { clock, advance, pending: () => timers.size };
}

describe('ReadoutPacer', () => {
  it('writes unpaced values at once, every time', () => {
    const { clock } = fakeClock();
    const pacer = new ReadoutPacer(200, clock);
    const shown: number[] = [];
    for (const v of [1, 2, 3]) pacer.write(() => shown.push(v), false);
    expect(shown).toEqual([1, 2, 3]);
  });

  it('paced: at most one write per interval, the newest one trailing', () => {
    const { clock, advance, pending } = fakeClock();
    const pacer = new ReadoutPacer(200, clock);
    const shown: number[] = [];
    pacer.write(() => shown.push(1), true); // nothing written for a while: at once
    for (const v of [2, 3, 4]) {
      advance(30);
      pacer.write(() => shown.push(v), true);
    }
    expect(shown).toEqual([1]);
    expect(pending()).toBe(1);
    advance(109); // 199 ms after the first write
    expect(shown).toEqual([1]);
    advance(1);
    expect(shown).toEqual([1, 4]);
    advance(1000);
    expect(shown).toEqual([1, 4]);
  });

  it('an unpaced write (the gesture ended) or a cancel drops the waiting one', () => {
    const { clock, advance, pending } = fakeClock();
    const pacer = new ReadoutPacer(200, clock);
    const shown: string[] = [];
    pacer.write(() => shown.push('a'), true);
    pacer.write(() => shown.push('stale'), true);
    pacer.write(() => shown.push('final'), false);
    expect(pending()).toBe(0);
    advance(500);
    expect(shown).toEqual(['a', 'final']);
    pacer.write(() => shown.push('b'), true); // the interval has passed: at once
    pacer.write(() => shown.push('cleared'), true);
    pacer.cancel();
    advance(500);
    expect(shown).toEqual(['a', 'final', 'b']);
  });
});
