/**
 * The motion player: a run of the dynamics (POST /api/dynamics, every step a frame) or the
 * scene's keyframes (model/keyframes.ts), shown frame by frame: the particles as dots, the arrows
 * and tracers of the browser's field at that frame, and streamlines traced in the browser
 * (model/frameLines.ts). Play / Pause / Step / Reset and a frame (or time) to seek; playing
 * follows real time on the injected clock, one field second a second, and stops at the end (or
 * starts again when the timeline loops). Reset shows the designed state (frame 0 / the first key).
 * `preview` shows a brush stroke's particles as it is drawn.
 */
import type { DynamicsRun } from '../api/dynamicsClient';
import type { Polyline } from '../api/types';
import { Emitter } from '../model/emitter';
import { frameLines } from '../model/frameLines';
import type { FieldParticle } from '../model/jetField';
import { type TimelineDoc, sortedKeys, statesAt, wrapTime } from '../model/keyframes';
import type { SolvedField } from '../view/fieldOverlay';

export interface MotionScreen {
  /** The browser's field (arrows, tracers, flow view) at the frame; null: nothing. */
  setSolved(solved: SolvedField | null): void;
  setStreamlines(lines: readonly Polyline[]): void;
  /** Dots where the particles are at the frame; null hides them. */
  setParticles(positions: readonly (readonly number[])[] | null): void;
  /** Call `tick` before every frame while set. */
  setAnimation(tick: (() => void) | null): void;
}

export type MotionSource = 'run' | 'timeline' | null;

export interface MotionState {
  readonly source: MotionSource;
  readonly playing: boolean;
  /** Frame index of a run (0 for a timeline). */
  readonly frame: number;
  readonly frames: number;
  readonly time: number;
  readonly start: number;
  readonly end: number;
  /** The Hamiltonian at the frame (runs only). */
  readonly energy: number | null;
  readonly relativeDrift: number | null;
  readonly warnings: readonly string[];
}

export interface MotionEvents {
  changed: MotionState;
}

export interface Scenery {
  readonly dim: 2 | 3;
  readonly a: number;
  readonly bounds: { readonly min: readonly number[]; readonly max: readonly number[] };
}

export class DynamicsPlayer {
  readonly events = new Emitter<MotionEvents>();
  private run: DynamicsRun | null = null;
  private timeline: TimelineDoc | null = null;
  private scenery: Scenery | null = null;
  private frame = 0;
  private time = 0;
  private playing = false;
  private last: number | null = null;
  private readonly tickFrame = () => this.tick();

  constructor(
    private readonly screen: MotionScreen,
    private readonly now: () => number = () => performance.now(),
  ) {}

  get state(): MotionState {
    const run = this.run;
    const [start, end] = this.span();
    return {
      source: run ? 'run' : this.timeline ? 'timeline' : null,
      playing: this.playing,
      frame: this.frame,
      frames: run ? run.t.length : 0,
      time: this.time,
      start,
      end,
      energy: run ? run.energy[this.frame] : null,
      relativeDrift: run ? run.energySummary.relativeDrift : null,
      warnings: run ? run.warnings : [],
    };
  }

  /** Show a run from its first frame (paused). */
  loadRun(run: DynamicsRun, scenery: Scenery): void {
    this.stop();
    this.run = run;
    this.timeline = null;
    this.scenery = scenery;
    this.seekFrame(0);
  }

  /** Show the scene's keyframes from the first key (paused). */
  loadTimeline(timeline: TimelineDoc, scenery: Scenery, time?: number): void {
    this.stop();
    this.run = null;
    this.timeline = timeline;
    this.scenery = scenery;
    this.seekTime(time ?? sortedKeys(timeline)[0].time);
  }

  /** Forget the motion and hide what it drew (the designed field comes back from the session). */
  clear(): void {
    const had = this.run !== null || this.timeline !== null;
    this.stop();
    this.run = null;
    this.timeline = null;
    if (had) {
      this.screen.setParticles(null);
      this.emit();
    }
  }

  play(): void {
    if (this.playing || (!this.run && !this.timeline)) return;
    const [start, end] = this.span();
    if (this.time >= end && !this.timeline?.loop) this.seekTime(start);
    this.playing = true;
    this.last = null;
    this.screen.setAnimation(this.tickFrame);
    this.emit();
  }

  pause(): void {
    if (!this.playing) return;
    this.stop();
    this.emit();
  }

  /** One frame on (a run) or one thirtieth of a second (a timeline); pauses. */
  step(): void {
    this.stop();
    if (this.run) this.seekFrame(Math.min(this.frame + 1, this.run.t.length - 1));
    else if (this.timeline) this.seekTime(this.time + 1 / 30);
  }

  /** Back to the designed state: frame 0, or the first key. */
  reset(): void {
    this.stop();
    if (this.run) this.seekFrame(0);
    else if (this.timeline) this.seekTime(this.span()[0]);
  }

  seekFrame(index: number): void {
    if (!this.run) return;
    this.frame = Math.max(0, Math.min(this.run.t.length - 1, Math.round(index)));
    this.time = this.run.t[this.frame];
    this.show();
  }

  seekTime(t: number): void {
    if (this.run) {
      this.seekFrame(this.frameAt(t));
      return;
    }
    if (!this.timeline) return;
    const [start, end] = this.span();
    this.time = this.timeline.loop ? wrapTime(this.timeline, t) : Math.max(start, Math.min(end, t));
    this.show();
  }

  private span(): [number, number] {
    if (this.run) return [this.run.t[0], this.run.t[this.run.t.length - 1]];
    if (this.timeline) {
      const keys = sortedKeys(this.timeline);
      return [keys[0].time, keys[keys.length - 1].time];
    }
    return [0, 0];
  }

  private stop(): void {
    if (this.playing) this.screen.setAnimation(null);
    this.playing = false;
    this.last = null;
  }

  private tick(): void {
    const now = this.now();
    const dt = this.last === null ? 0 : Math.min(0.25, (now - this.last) / 1000);
    this.last = now;
    if (dt === 0) return;
    const [, end] = this.span();
    const next = this.time + dt;
    if (next >= end && !this.timeline?.loop) {
      this.seekTime(end);
      this.pause();
      return;
    }
    const k = this.run ? this.frameAt(next) : -1;
    // between two frames of a run: keep the clock going, redraw nothing
    if (k === this.frame) this.time = next;
    else this.seekTime(next);
  }

  /** The run's last frame at or before `t`. */
  private frameAt(t: number): number {
    const times = this.run!.t;
    let k = 0;
    while (k + 1 < times.length && times[k + 1] <= t + 1e-12) k++;
    return k;
  }

  /**
   * Dots where a brush stroke has its particles while it is drawn (the brushed one and its
   * scatter), the motion loaded staying as it is; null: back to the motion's own dots, or none.
   */
  preview(positions: readonly (readonly number[])[] | null): void {
    if (positions) this.screen.setParticles(positions);
    else if (this.scenery && (this.run || this.timeline)) this.show();
    else this.screen.setParticles(null);
  }

  /** The particles at the frame or time on screen (none when nothing is loaded). */
  shownParticles(): FieldParticle[] {
    return this.run || this.timeline ? this.particles() : [];
  }

  private particles(): FieldParticle[] {
    if (this.run) {
      const { q, p, mu, sigma } = this.run;
      const f = this.frame;
      return q[f].map((position, i) => ({ position, momentum: p[f][i], mu: mu[f][i], sigma }));
    }
    return statesAt(this.timeline!, this.time).map((s) => ({
      position: s.position,
      momentum: s.momentum,
      mu: s.mu,
      sigma: s.sigma,
    }));
  }

  private show(): void {
    const scenery = this.scenery;
    if (!scenery) return;
    const particles = this.particles();
    const { dim, a, bounds } = scenery;
    this.screen.setParticles(particles.map((p) => p.position));
    this.screen.setSolved({ particles, dim, a, bounds });
    this.screen.setStreamlines(frameLines(particles, dim, a, bounds));
    this.emit();
  }

  private emit(): void {
    this.events.emit('changed', this.state);
  }
}
