/**
 * Grid snapping for placing and dragging: coordinates rounded to multiples of a step (the grid
 * through the origin). A drag of several particles snaps the grabbed particle and moves the
 * others by the same offset, so the selection keeps its shape. The settings are editor state
 * (not part of the scene) with a typed change event for the panel, the shortcut and the gizmo.
 */
import { Emitter } from '../model/emitter';

export const DEFAULT_SNAP_STEP = 0.25;

function checkStep(step: number): number {
  if (!(typeof step === 'number' && step > 0 && Number.isFinite(step)))
    throw new RangeError(`snap step must be a number > 0, got ${step}`);
  return step;
}

/**
 * Round to the nearest multiple of `step` (12 significant digits, so 0.1 steps print as 0.3, not
 * 0.30000000000000004).
 */
export function snapValue(x: number, step: number): number {
  checkStep(step);
  return Number((Math.round(x / step) * step).toPrecision(12)) + 0;
}

/** `point` with its first `axes` coordinates (all by default) snapped; the rest kept. */
export function snapPoint(point: readonly number[], step: number, axes = point.length): number[] {
  return point.map((x, i) => (i < axes ? snapValue(x, step) : x));
}

/**
 * The offset that puts `anchor + offset` on the grid (first `axes` coordinates; the others pass
 * through).
 */
export function snappedOffset(
  anchor: readonly number[],
  offset: readonly number[],
  step: number,
  axes = anchor.length,
): number[] {
  return anchor.map((a, i) => (i < axes ? snapValue(a + offset[i], step) - a : offset[i]));
}

export interface SnapEvents {
  changed: { enabled: boolean; step: number };
}

export class SnapSettings {
  readonly events = new Emitter<SnapEvents>();
  private on = false;
  private size: number;

  constructor(options: { enabled?: boolean; step?: number } = {}) {
    this.size = checkStep(options.step ?? DEFAULT_SNAP_STEP);
    this.on = options.enabled ?? false;
  }

  get enabled(): boolean {
    return this.on;
  }

  get step(): number {
    return this.size;
  }

  /** The step when snapping is on, else null. */
  get active(): number | null {
    return this.on ? this.size : null;
  }

  setEnabled(enabled: boolean): void {
    if (enabled === this.on) return;
    this.on = enabled;
    this.emit();
  }

  toggle(): void {
    this.setEnabled(!this.on);
  }

  setStep(step: number): void {
    const next = checkStep(step);
    if (next === this.size) return;
    this.size = next;
    this.emit();
  }

  private emit(): void {
    this.events.emit('changed', { enabled: this.on, step: this.size });
  }
}
