/**
 * The phase of the streamlines' moving dashes (view/streamlineMaterial.ts), advanced by the time
 * between frames of an injected clock. It stands still while any pause reason holds (the tab is
 * hidden, a gesture is under way, the user turned it off or asks the system for reduced motion,
 * nothing is drawn), and takes up again without a jump: the first frame after a pause only notes
 * the time.
 */

export type DashPauseReason = 'off' | 'hidden' | 'gesture' | 'no lines' | 'reduced motion';

export interface DashAnimationOptions {
  /** World length of one dash, head to head (> 0). */
  readonly period: number;
  /** Dash periods travelled per second (>= 0). */
  readonly rate?: number;
  /** The longest frame gap that counts in full (seconds): a stall does not jump the dashes. */
  readonly maxStep?: number;
}

export class DashAnimation {
  period: number;
  private readonly rate: number;
  private readonly maxStep: number;
  private readonly reasons = new Set<DashPauseReason>();
  private last: number | null = null;
  private travelled = 0;

  constructor(options: DashAnimationOptions) {
    if (!(options.period > 0)) throw new RangeError(`period must be > 0, got ${options.period}`);
    const rate = options.rate ?? 0.6;
    if (!(rate >= 0 && Number.isFinite(rate)))
      throw new RangeError(`rate must be a finite number >= 0, got ${rate}`);
    this.period = options.period;
    this.rate = rate;
    this.maxStep = options.maxStep ?? 0.1;
  }

  /** World distance the dash heads have moved downstream, in [0, period). */
  get phase(): number {
    return this.travelled % this.period;
  }

  get running(): boolean {
    return this.reasons.size === 0;
  }

  /** Why it stands still (empty while running). */
  get pausedFor(): readonly DashPauseReason[] {
    return [...this.reasons];
  }

  setPaused(reason: DashPauseReason, paused: boolean): void {
    if (paused) this.reasons.add(reason);
    else this.reasons.delete(reason);
    this.last = null;
  }

  /**
   * A frame at clock time `nowMs`: moves the phase by the time since the last frame (at most
   * maxStep) while running. Returns whether it moved.
   */
  frame(nowMs: number): boolean {
    if (!this.running) return false;
    const last = this.last;
    this.last = nowMs;
    if (last === null) return false;
    const dt = Math.min(this.maxStep, Math.max(0, (nowMs - last) / 1000));
    if (dt === 0) return false;
    this.travelled = (this.travelled + dt * this.rate * this.period) % (1e6 * this.period);
    return true;
  }
}
