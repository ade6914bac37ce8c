/**
 * Paces a readout (the solve report, the speed legend) while a gesture is in progress: during a
 * drag the session answers 20-30 revisions a second, and rewriting the numbers of each costs the
 * page a style, layout, raster and composite of their boxes on the main thread that also draws
 * the frame, for digits nobody can read at that rate. Paced, a readout shows the newest values at
 * most every `intervalMs` (a trailing write shows the last ones); unpaced writes go through at once
 * and drop a waiting one.
 */
import { globalTimers, type TimerLike } from '../model/timers';

/** The clock and timers a pacer uses (the page's by default; injected in tests). */
export interface PacerClock extends TimerLike {
  now(): number;
}

/** Readouts rewritten at most this often during a gesture: 5 a second, still live to the eye. */
const READOUT_INTERVAL_MS = 200;

const pageClock: PacerClock = { ...globalTimers, now: () => performance.now() };

export class ReadoutPacer {
  private last = -Infinity;
  private waiting: (() => void) | null = null;
  private timer: unknown = null;

  constructor(
    private readonly intervalMs: number = READOUT_INTERVAL_MS,
    private readonly clock: PacerClock = pageClock,
  ) {}

  /**
   * Run `show` now unless `paced` and the last write was under `intervalMs` ago: then it waits
   * (replacing a waiting one).
   */
  write(show: () => void, paced: boolean): void {
    const now = this.clock.now();
    const wait = this.last + this.intervalMs - now;
    if (!paced || wait <= 0) {
      this.cancel();
      this.run(show, now);
      return;
    }
    this.waiting = show;
    this.timer ??= this.clock.setTimeout(() => {
      this.timer = null;
      const next = this.waiting;
      this.waiting = null;
      if (next) this.run(next, this.clock.now());
    }, wait);
  }

  /** Drop the waiting write (the readout was cleared or replaced meanwhile). */
  cancel(): void {
    if (this.timer !== null) this.clock.clearTimeout(this.timer);
    this.timer = null;
    this.waiting = null;
  }

  private run(show: () => void, now: number): void {
    this.last = now;
    show();
  }
}
