/**
 * Numbers typed into the panels: parsed and checked exactly as typed (never rounded, never
 * clamped), shown rounded for reading only, and the slider ranges that follow the scene box.
 * Pure: no DOM, no Tweakpane.
 */

/** What a field accepts. Values outside a slider's range are fine; these rules are not. */
export interface NumberRule {
  /** The value must be greater than 0 (sigma, radius, spacing). */
  positive?: boolean;
  /** The value must be a whole number (count, seed). */
  integer?: boolean;
  /** The smallest accepted value (inclusive), e.g. 1 for a count. */
  atLeast?: number;
}

export type Parsed = { ok: true; value: number } | { ok: false; message: string };

/** `value` checked against `rule`: the value itself or why it is refused. */
export function checkNumber(value: number, rule: NumberRule = {}): Parsed {
  if (!Number.isFinite(value)) return { ok: false, message: 'must be a finite number' };
  if (rule.positive && !(value > 0)) return { ok: false, message: 'must be greater than 0' };
  if (rule.integer && !Number.isInteger(value))
    return { ok: false, message: 'must be a whole number' };
  if (rule.atLeast !== undefined && value < rule.atLeast)
    return { ok: false, message: `must be at least ${rule.atLeast}` };
  return { ok: true, value };
}

/** The number typed as `text` ("0.5", "-2", "1e-3"), exactly, or why it is refused. */
export function parseTypedNumber(text: string, rule: NumberRule = {}): Parsed {
  const trimmed = text.trim();
  // Number('') and Number(' ') are 0: an empty field is not a number
  const value = trimmed === '' ? NaN : Number(trimmed);
  if (Number.isNaN(value)) return { ok: false, message: `"${trimmed}" is not a number` };
  return checkNumber(value, rule);
}

/** A value for reading: at most 6 significant digits (the stored value keeps all of them). */
export function formatNumber(value: number): string {
  if (!Number.isFinite(value)) return String(value);
  return String(Number(value.toPrecision(6)));
}

export interface SliderRange {
  min: number;
  max: number;
}

interface Box {
  min: readonly number[];
  max: readonly number[];
}

/** Length of the box's diagonal (in the scene's dimension). */
export function boxDiagonal(box: Box): number {
  return Math.hypot(...box.min.map((lo, i) => box.max[i] - lo));
}

/** Sigma's slider: from a thousandth of the box diagonal up to the diagonal. */
export function sigmaRange(box: Box): SliderRange {
  const diagonal = boxDiagonal(box);
  return { min: diagonal / 1000, max: diagonal };
}

/** A position's slider along `axis`: the box's extent on that axis. */
export function positionRange(box: Box, axis: number): SliderRange {
  return { min: box.min[axis], max: box.max[axis] };
}

/** `range` grown to hold `value`, so that showing a value never clamps it. */
export function rangeHolding(range: SliderRange, value: number): SliderRange {
  if (!Number.isFinite(value)) return range;
  return { min: Math.min(range.min, value), max: Math.max(range.max, value) };
}

/** A keyboard step of about a hundredth of the range (1, 2 or 5 times a power of ten). */
export function stepForRange(range: SliderRange): number {
  const raw = (range.max - range.min) / 100;
  if (!(raw > 0)) return 0.01;
  const power = 10 ** Math.floor(Math.log10(raw));
  const mantissa = raw / power;
  return (mantissa < 2 ? 1 : mantissa < 5 ? 2 : 5) * power;
}
