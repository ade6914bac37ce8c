import { describe, expect, it } from 'vitest';
import {
  boxDiagonal,
  checkNumber,
  formatNumber,
  parseTypedNumber,
  positionRange,
  rangeHolding,
  sigmaRange,
  stepForRange,
} from '../../src/panels/typedNumber';

describe('typed numbers', () => {
  it('keeps every digit typed', () => {
    expect(parseTypedNumber('0.5')).toEqual({ ok: true, value: 0.5 });
    expect(parseTypedNumber(' 0.777 ', { positive: true })).toEqual({ ok: true, value: 0.777 });
    expect(parseTypedNumber('-0.987654')).toEqual({ ok: true, value: -0.987654 });
    expect(parseTypedNumber('1e-9', { positive: true })).toEqual({ ok: true, value: 1e-9 });
    expect(parseTypedNumber('1e9', { positive: true })).toEqual({ ok: true, value: 1e9 });
  });

  it('refuses text, empty fields, infinities and what the rule forbids, saying why', () => {
    expect(parseTypedNumber('abc')).toEqual({ ok: false, message: '"abc" is not a number' });
    expect(parseTypedNumber('  ').ok).toBe(false);
    expect(parseTypedNumber('Infinity')).toEqual({ ok: false, message: 'must be a finite number' });
    expect(parseTypedNumber('0', { positive: true })).toEqual({
      ok: false,
      message: 'must be greater than 0',
    });
    expect(parseTypedNumber('-1', { positive: true }).ok).toBe(false);
    expect(parseTypedNumber('2.5', { integer: true })).toEqual({
      ok: false,
      message: 'must be a whole number',
    });
    expect(parseTypedNumber('0', { integer: true, atLeast: 1 })).toEqual({
      ok: false,
      message: 'must be at least 1',
    });
    expect(checkNumber(NaN).ok).toBe(false);
  });

  it('rounds for display only', () => {
    expect(formatNumber(0.123456789)).toBe('0.123457');
    expect(formatNumber(0.5)).toBe('0.5');
    expect(formatNumber(8)).toBe('8');
    expect(formatNumber(1e-9)).toBe('1e-9');
  });
});

describe('slider ranges of a scene', () => {
  const box100 = { min: [0, 0], max: [100, 100] };

  it('sigma reaches the box diagonal', () => {
    expect(boxDiagonal(box100)).toBeCloseTo(141.4214, 4);
    expect(sigmaRange(box100).max).toBeCloseTo(141.4214, 4);
    expect(sigmaRange(box100).min).toBeGreaterThan(0);
    expect(boxDiagonal({ min: [0, 0, 0], max: [1, 2, 2] })).toBe(3);
  });

  it('positions stay within the box', () => {
    expect(positionRange({ min: [-3, -2], max: [3, 2] }, 1)).toEqual({ min: -2, max: 2 });
  });

  it('grows to hold a value beyond it, so that showing it never clamps', () => {
    expect(rangeHolding({ min: 0.1, max: 3 }, 6.25)).toEqual({ min: 0.1, max: 6.25 });
    expect(rangeHolding({ min: 0.1, max: 3 }, 1e-9)).toEqual({ min: 1e-9, max: 3 });
    expect(rangeHolding({ min: 0.1, max: 3 }, 1)).toEqual({ min: 0.1, max: 3 });
  });

  it('steps by 1, 2 or 5 times a power of ten', () => {
    expect(stepForRange({ min: 0, max: 100 })).toBe(1);
    expect(stepForRange({ min: 0, max: 3 })).toBeCloseTo(0.02, 12);
    expect(stepForRange({ min: 0, max: 7 })).toBeCloseTo(0.05, 12);
  });
});
