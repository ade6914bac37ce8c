/**
 * The phase of the streamlines' moving dashes (view/streamlineMaterial.ts), advanced by the time
 * between frames of an injected clock. It stands still while any pause reason holds (the tab is
 * hidden, a gesture is under way, the user turned it off or asks the system for reduced motion,
 * nothing is drawn, nobody has touched the page for a while), and takes up again without a jump:
 * the first frame after a pause only notes the time. DashPacing says how often its frames are
 * drawn and when an unattended page holds them.
 */

export type DashPauseReason =
  | 'off'
  | 'hidden'
  | 'gesture'
  | 'no lines'
  | 'reduced motion'
  | 'no input';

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

  /** Whether `reason` holds it now. */
  pausedBy(reason: DashPauseReason): boolean {
    return this.reasons.has(reason);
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

/** How often the animation draws, and how long it runs on a page nobody touches. */
export interface DashPacingRules {
  /** Least time between drawn frames (ms, >= 0). */
  readonly intervalMs: number;
  /** Without input (or a new picture of the flow) for this long (ms) the dashes hold. */
  readonly holdAfterMs: number;
}

/**
 * With a GPU a frame costs the page little: 30 a second, held after two minutes unattended (an
 * idle tab need not keep the GPU and the battery busy).
 */
export const GPU_PACING: DashPacingRules = { intervalMs: 33, holdAfterMs: 120_000 };
/**
 * On a software rasteriser every frame is drawn by the CPU at full size (tens of ms for a large
 * scene): 5 a second, which still reads as moving dashes, and held after 30 s without input, so
 * that a page left open does not keep a core busy.
 */
export const SOFTWARE_PACING: DashPacingRules = { intervalMs: 200, holdAfterMs: 30_000 };

/**
 * When the animation draws a frame, by an injected clock: at most one per `intervalMs`, and none
 * once `holdAfterMs` passed since the last input or new picture (`touched`) until the next one.
 */
export class DashPacing {
  private lastDrawn = -Infinity;
  private lastTouched: number;

  constructor(
    readonly rules: DashPacingRules,
    nowMs: number,
  ) {
    if (!(rules.intervalMs >= 0))
      throw new RangeError(`intervalMs must be >= 0, got ${rules.intervalMs}`);
    if (!(rules.holdAfterMs > 0))
      throw new RangeError(`holdAfterMs must be > 0, got ${rules.holdAfterMs}`);
    this.lastTouched = nowMs;
  }

  /** Input (a pointer move, a key) or a new picture at `nowMs`: the hold starts over. */
  touched(nowMs: number): void {
    this.lastTouched = Math.max(this.lastTouched, nowMs);
  }

  /** Whether the page has been left alone long enough at `nowMs` for the dashes to hold. */
  holding(nowMs: number): boolean {
    return nowMs - this.lastTouched >= this.rules.holdAfterMs;
  }

  /**
   * A frame of the loop at `nowMs`: 'hold' once left alone too long, 'draw' when an interval
   * passed since the last drawn frame (which it then is), else 'skip'.
   */
  frame(nowMs: number): 'draw' | 'skip' | 'hold' {
    if (this.holding(nowMs)) return 'hold';
    if (nowMs - this.lastDrawn < this.rules.intervalMs) return 'skip';
    this.lastDrawn = nowMs;
    return 'draw';
  }
}
