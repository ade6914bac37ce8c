/**
 * The smoke preview: a density grid over the scene box (2D: model/smoke.ts at 256 cells a side;
 * 3D: model/smoke3d.ts at 48), carried by the browser's evaluation of the solved field (sampled
 * once per solve while the smoke is on), with play / pause / reset, puffs and an emitter. While
 * it plays the viewport runs a render loop; paused, nothing is drawn. The step follows real time
 * (the injected clock), capped per frame so a slow or hidden frame does not jump, and scaled as
 * the tracers are: the fastest flow crosses a quarter of the box per second.
 */
import { JetField } from '../model/jetField';
import { Emitter } from '../model/emitter';
import { SmokeGrid, type SmokeSource } from '../model/smoke';
import { SmokeGrid3d } from '../model/smoke3d';
import type { SolvedField } from '../view/fieldOverlay';
import type { SmokeImage } from '../view/smokeLayer';

export interface SmokeTarget {
  /** Draw the density (opacity 1 - exp(-d / scale)); null hides it. */
  setSmoke(image: SmokeImage | null, scale?: number): void;
  /** Run `tick` before every frame while set (null: back to drawing on demand). */
  setAnimation(tick: (() => void) | null, key: 'smoke'): void;
}

export interface SmokeState {
  /** The preview can run (2D and 3D scenes). */
  readonly available: boolean;
  readonly dim: 2 | 3;
  readonly enabled: boolean;
  readonly playing: boolean;
  readonly emitter: boolean;
  readonly steps: number;
  /** Field time simulated since the last reset. */
  readonly time: number;
  readonly total: number;
  /** Mass-weighted centre (dim numbers). */
  readonly centroid: readonly number[] | null;
}

export interface SmokeEvents {
  changed: SmokeState;
}

export interface SmokePreviewOptions {
  /** Milliseconds (performance.now by default). */
  readonly now?: () => number;
  /** Largest real time one frame advances (seconds). */
  readonly maxFrameSeconds?: number;
  readonly resolution?: number;
  /** Cells along the longer side of a 3D box. */
  readonly resolution3d?: number;
  /** The fastest flow crosses at most this fraction of the box per second. */
  readonly crossing?: number;
}

type Box = { readonly min: readonly number[]; readonly max: readonly number[] };

const sameBox = (a: Box, b: Box) =>
  a.min.every((x, i) => x === b.min[i]) && a.max.every((x, i) => x === b.max[i]);

/** The status line's hint while the smoke tool is on. */
export const SMOKE_HINT = 'Smoke: click in the box to place a puff (Smoke preview: scene panel).';

export class SmokePreview {
  readonly events = new Emitter<SmokeEvents>();
  private dim: 2 | 3 = 2;
  private box: Box = { min: [-1, -1], max: [1, 1] };
  private solved: SolvedField | null = null;
  private grid: SmokeGrid | SmokeGrid3d | null = null;
  /** The grid's velocity is from the newest solve. */
  private sampled = false;
  private playing = false;
  private emitterOn = false;
  private emitterAt: number[] | null = null;
  private timeScale = 1;
  private last: number | null = null;
  private readonly now: () => number;
  private readonly maxFrame: number;
  private readonly tickFrame = () => this.tick();

  constructor(
    private readonly target: SmokeTarget,
    private readonly options: SmokePreviewOptions = {},
  ) {
    this.now = options.now ?? (() => performance.now());
    this.maxFrame = options.maxFrameSeconds ?? 0.05;
  }

  get state(): SmokeState {
    const grid = this.grid;
    return {
      available: true,
      dim: this.dim,
      enabled: grid !== null,
      playing: this.playing,
      emitter: this.emitterOn,
      steps: grid?.steps ?? 0,
      time: grid?.time ?? 0,
      total: grid?.total ?? 0,
      centroid: grid?.centroid() ?? null,
    };
  }

  /** The scene's dimension and box (a new box or dimension starts an empty grid). */
  setScene(dim: 2 | 3, box: Box): void {
    if (dim === this.dim && sameBox(box, this.box)) return;
    this.dim = dim;
    this.box = { min: [...box.min], max: [...box.max] };
    this.emitterAt = null;
    if (!this.grid) return this.changed();
    this.grid = this.makeGrid();
    this.draw();
    this.changed();
  }

  /** The newest solved particles (null: none, still air). */
  setSolved(solved: SolvedField | null): void {
    this.solved = solved;
    this.sampled = false;
    if (this.grid) this.sampleVelocity(this.grid);
  }

  setEnabled(on: boolean): void {
    if (on === (this.grid !== null)) return;
    if (on) {
      this.grid = this.makeGrid();
      this.draw();
      this.play();
      return;
    }
    this.pause();
    this.grid = null;
    this.target.setSmoke(null);
    this.changed();
  }

  play(): void {
    if (!this.grid) this.setEnabled(true);
    if (!this.grid || this.playing) return;
    this.playing = true;
    this.last = null;
    this.target.setAnimation(this.tickFrame, 'smoke');
    this.changed();
  }

  pause(): void {
    if (!this.playing) return;
    this.playing = false;
    this.target.setAnimation(null, 'smoke');
    this.changed();
  }

  togglePlay(): void {
    if (this.playing) this.pause();
    else this.play();
  }

  /** Empty the grid (play state and emitter stay). */
  reset(): void {
    if (!this.grid) return;
    this.grid.reset();
    this.draw();
    this.changed();
  }

  /**
   * A puff at `position` (the box centre by default); the emitter moves there too. Turns the
   * smoke on. Returns false when nothing was placed (a point of another dimension).
   */
  puff(position?: readonly number[]): boolean {
    if (position && position.length < this.dim) return false;
    if (!this.grid) this.setEnabled(true);
    const grid = this.grid;
    if (!grid) return false;
    const at = position ? position.slice(0, this.dim) : this.centre();
    this.emitterAt = at;
    grid.addPuff(this.source(at, 1));
    if (this.emitterOn) grid.setEmitter(this.source(at, 1));
    this.draw();
    this.changed();
    return true;
  }

  /** The continuous emitter (at the last puff, or the box centre): one puff's mass a second. */
  setEmitterEnabled(on: boolean): void {
    this.emitterOn = on;
    if (on && !this.grid) this.setEnabled(true);
    this.grid?.setEmitter(on ? this.source(this.emitterAt ?? this.centre(), 1) : null);
    this.changed();
  }

  /** One frame of the loop: advance by the real time since the last (capped), then draw. */
  tick(): void {
    const grid = this.grid;
    if (!grid || !this.playing) return;
    const now = this.now();
    const seconds = this.last === null ? 1 / 60 : Math.min(this.maxFrame, (now - this.last) / 1000);
    this.last = now;
    grid.step(Math.max(0, seconds) * this.timeScale);
    this.draw();
  }

  private makeGrid(): SmokeGrid | SmokeGrid3d {
    const grid =
      this.dim === 3
        ? new SmokeGrid3d({ bounds: this.box, resolution: this.options.resolution3d })
        : new SmokeGrid({ bounds: this.box, resolution: this.options.resolution });
    this.sampled = false;
    this.sampleVelocity(grid);
    if (this.emitterOn) grid.setEmitter(this.source(this.emitterAt ?? this.centre(), 1));
    return grid;
  }

  private sampleVelocity(grid: SmokeGrid | SmokeGrid3d): void {
    if (this.sampled) return;
    this.sampled = true;
    const solved = this.solved;
    if (solved && solved.dim === this.dim && solved.particles.length > 0) {
      grid.sampleVelocity(new JetField(solved.particles, { dim: solved.dim, a: solved.a }));
    } else {
      grid.clearVelocity();
    }
    const extent = Math.max(...this.box.max.map((hi, i) => hi - this.box.min[i]));
    const crossing = this.options.crossing ?? 0.25;
    this.timeScale = grid.maxSpeed > 0 ? Math.min(1, (crossing * extent) / grid.maxSpeed) : 1;
  }

  /** Radius 3 % of the longer side (3D: 5 %, a few of its coarser cells); `peak` at its centre. */
  private source(at: readonly number[], peak: number): SmokeSource {
    const radius = (this.dim === 3 ? 0.05 : 0.03) * this.extent();
    const gaussian =
      this.dim === 3 ? (2 * Math.PI) ** 1.5 * radius ** 3 : 2 * Math.PI * radius ** 2;
    return { position: at, radius, amount: peak * gaussian };
  }

  private extent(): number {
    return Math.max(...this.box.max.map((hi, i) => hi - this.box.min[i]));
  }

  private centre(): number[] {
    return this.box.min.slice(0, this.dim).map((lo, i) => (lo + this.box.max[i]) / 2);
  }

  private draw(): void {
    // a puff's centre (density 1) draws at opacity 1 - e^-2
    if (this.grid) this.target.setSmoke(this.grid, 0.5);
  }

  private changed(): void {
    this.events.emit('changed', this.state);
  }
}
