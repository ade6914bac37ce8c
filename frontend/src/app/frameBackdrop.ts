/**
 * A loaded simulation frame shown under the lines and deformed live by the scene's flow over the
 * edit time T (model/frameDeform.ts): each new solve or T draws a coarse preview at once (paths
 * on a lattice of every few cells through a coarser velocity grid) and, once the edits rest, the
 * full one (every cell's path). The frame is shown on a grid of at most 256 cells a side in 2D
 * and 48 in 3D (block-averaged); the diagnostics (mass change, largest displacement) are those
 * of that preview, the export's are the server's.
 */
import { downsample, type DensityGrid, centroidOf } from '../model/densityGrid';
import { Emitter } from '../model/emitter';
import { deformDensity, type DeformResult } from '../model/frameDeform';
import { JetField } from '../model/jetField';
import { peakOf } from '../model/smokeSources';
import type { SimulationFrame } from '../model/simulationFrame';
import { globalTimers, type TimerLike } from '../model/timers';
import { VelocityGrid } from '../model/velocityGrid';
import type { SolvedField } from '../view/fieldOverlay';
import type { DensityImage } from '../view/densityLayer';

export interface BackdropTarget {
  /** Draw the density (opacity 1 - exp(-d / scale)); null hides it. */
  setBackdrop(image: DensityImage | null, scale?: number): void;
}

export type BackdropQuality = 'none' | 'coarse' | 'full';

export interface BackdropState {
  readonly loaded: boolean;
  readonly name: string;
  readonly dim: 2 | 3 | null;
  /** The file's grid, and the grid the preview runs on. */
  readonly resolution: readonly number[];
  readonly previewShape: readonly number[];
  /** The scalar shown ('density', another scalar's name, or 'speed'). */
  readonly shown: string;
  readonly time: number;
  /** Showing the frame as loaded instead of deformed. */
  readonly before: boolean;
  /** What is drawn: no deform yet, a coarse one or the full one. */
  readonly quality: BackdropQuality;
  /** Deforms computed since the frame was loaded. */
  readonly builds: number;
  readonly massBefore: number;
  readonly massAfter: number;
  readonly massChange: number;
  readonly maxDisplacement: number;
  /** Mass-weighted centre of what is drawn. */
  readonly centroid: readonly number[] | null;
  /** Milliseconds the last deform took. */
  readonly computeMs: number;
  /** Why the frame is not deformed (another dimension than the scene), or null. */
  readonly note: string | null;
}

export interface BackdropEvents {
  changed: BackdropState;
}

export interface FrameBackdropOptions {
  readonly timers?: TimerLike;
  /** Quiet time after the last edit before the full pass (ms). */
  readonly restMs?: number;
  readonly now?: () => number;
}

/**
 * Cells a side of the preview grid; per pass, the paths traced along the longer side (the
 * lattice's stride follows) and the velocity grid's nodes.
 */
const PREVIEW = {
  2: { cells: 256, coarse: { paths: 64, nodes: 33 }, full: { paths: Infinity, nodes: 65 } },
  3: { cells: 48, coarse: { paths: 16, nodes: 13 }, full: { paths: Infinity, nodes: 25 } },
} as const;

export class FrameBackdrop {
  readonly events = new Emitter<BackdropEvents>();
  private frame: SimulationFrame | null = null;
  private name = '';
  private grid: DensityGrid | null = null;
  /** The loaded frame's peak density (the backdrop's opacity scale), found once per load. */
  private peak = 0;
  private solved: SolvedField | null = null;
  private time = 1;
  private before = false;
  private quality: BackdropQuality = 'none';
  private result: DeformResult | null = null;
  private builds = 0;
  private computeMs = 0;
  private note: string | null = null;
  private restTimer: unknown = null;
  private readonly timers: TimerLike;
  private readonly restMs: number;
  private readonly now: () => number;
  /** Velocity grids of the current solve, by pass (sampled once each). */
  private velocity: { coarse?: VelocityGrid; full?: VelocityGrid } = {};

  constructor(
    private readonly target: BackdropTarget,
    options: FrameBackdropOptions = {},
  ) {
    this.timers = options.timers ?? globalTimers;
    this.restMs = options.restMs ?? 150;
    this.now = options.now ?? (() => Date.now());
  }

  get state(): BackdropState {
    const grid = this.grid;
    const result = this.result;
    const drawn = this.drawnDensity();
    return {
      loaded: grid !== null,
      name: this.name,
      dim: this.frame?.dim ?? null,
      resolution: this.frame?.resolution ?? [],
      previewShape: grid ? grid.shape.slice(0, grid.dim) : [],
      shown: this.frame?.shown ?? '',
      time: this.time,
      before: this.before,
      quality: this.quality,
      builds: this.builds,
      massBefore: result?.massBefore ?? 0,
      massAfter: result?.massAfter ?? 0,
      massChange: result?.massChange ?? 0,
      maxDisplacement: result?.maxDisplacement ?? 0,
      centroid: grid && drawn ? centroidOf(grid, drawn) : null,
      computeMs: this.computeMs,
      note: this.note,
    };
  }

  /** The frame as loaded (null: none), named for the panel and the export. */
  get loadedFrame(): SimulationFrame | null {
    return this.frame;
  }

  get editTime(): number {
    return this.time;
  }

  /** Show `frame` (replacing any other) and deform it by the current solve. */
  load(frame: SimulationFrame, name: string): void {
    this.frame = frame;
    this.name = name;
    this.grid = downsample(frame.grid, PREVIEW[frame.dim].cells);
    this.peak = peakOf(this.grid.data);
    this.builds = 0;
    this.result = null;
    this.refresh();
  }

  /** Remove the backdrop. */
  clear(): void {
    this.cancelRest();
    this.frame = null;
    this.grid = null;
    this.result = null;
    this.quality = 'none';
    this.note = null;
    this.target.setBackdrop(null);
    this.changed();
  }

  /** The newest solved field (null: none, still air). */
  setSolved(solved: SolvedField | null): void {
    this.solved = solved;
    this.velocity = {};
    if (this.grid) this.refresh();
  }

  /** The edit time T the flow runs for. */
  setTime(time: number): void {
    if (!Number.isFinite(time)) throw new RangeError(`T must be a finite number, got ${time}`);
    if (time === this.time) return;
    this.time = time;
    if (this.grid) this.refresh();
  }

  /** Show the frame as loaded (true) or deformed (false). */
  setBefore(before: boolean): void {
    if (before === this.before) return;
    this.before = before;
    this.draw();
    this.changed();
  }

  /** A coarse pass now, the full one once nothing changes for restMs. */
  private refresh(): void {
    this.compute('coarse');
    this.cancelRest();
    this.restTimer = this.timers.setTimeout(() => {
      this.restTimer = null;
      this.compute('full');
    }, this.restMs);
  }

  private cancelRest(): void {
    if (this.restTimer !== null) this.timers.clearTimeout(this.restTimer);
    this.restTimer = null;
  }

  private compute(pass: 'coarse' | 'full'): void {
    const grid = this.grid;
    if (!grid) return;
    const start = this.now();
    const velocity = this.velocityFor(pass, grid);
    const longest = Math.max(...grid.shape);
    const stride = Math.max(1, Math.floor(longest / PREVIEW[grid.dim][pass].paths));
    this.result = deformDensity(grid, velocity, this.time, { stride });
    this.computeMs = this.now() - start;
    this.quality = pass;
    this.builds += 1;
    this.draw();
    this.changed();
  }

  /** The solve's velocity over the frame's box (still air when none or of another dim). */
  private velocityFor(pass: 'coarse' | 'full', grid: DensityGrid): VelocityGrid {
    const cached = this.velocity[pass];
    if (cached) return cached;
    const box = { min: grid.min, max: grid.max };
    const solved = this.solved;
    this.note = null;
    let velocity: VelocityGrid;
    if (solved && solved.dim !== grid.dim) {
      this.note = `The frame is ${grid.dim}D and the scene ${solved.dim}D: shown as loaded.`;
      velocity = VelocityGrid.still(box);
    } else if (solved && solved.particles.length > 0) {
      const field = new JetField(solved.particles, { dim: solved.dim, a: solved.a });
      velocity = VelocityGrid.sample(field, box, PREVIEW[grid.dim][pass].nodes);
    } else {
      velocity = VelocityGrid.still(box);
    }
    this.velocity[pass] = velocity;
    return velocity;
  }

  private drawnDensity(): Float32Array | null {
    if (!this.grid) return null;
    return this.before || !this.result ? this.grid.data : this.result.density;
  }

  private draw(): void {
    const grid = this.grid;
    const density = this.drawnDensity();
    if (!grid || !density) return;
    const [nx, ny, nz] = grid.shape;
    // the frame's peak draws at opacity 1 - e^-2, as a smoke puff's centre does
    const scale = this.peak / 2 || 1;
    this.target.setBackdrop({ nx, ny, nz, density, min: grid.min, max: grid.max }, scale);
  }

  private changed(): void {
    this.events.emit('changed', this.state);
  }
}
