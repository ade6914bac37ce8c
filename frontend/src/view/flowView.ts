/**
 * The flow view: what the Flow view panel's settings (model/flowViewSettings.ts) draw over the
 * session's streamlines. It stands between the presenter and the viewport: a set of lines is
 * coloured (by speed, or by a scalar evaluated in the browser from the solved particles,
 * model/flowScalars.ts) before it is drawn; dashes show the direction of u and move while the page
 * is idle; a scalar slice is drawn under the lines, filled in idle time; the tracers' trails and
 * the 3D depth cue are its layers too. It publishes its state on the viewport's root:
 * data-flow-coloring, data-flow-line-range, data-flow-dashes, data-flow-animating,
 * data-flow-paused, data-flow-phase, data-flow-slice, data-flow-slice-rows, data-flow-slice-range,
 * data-flow-slice-centre, data-flow-trails and data-flow-depth-cue.
 *
 * Nothing of it may slow a drag, nor keep an idle page busy: the animation stops while a pointer
 * is pressed on the view and while the tab is hidden, draws at most 30 frames a second (5 on a
 * software rasteriser) and holds on a page left alone (model/dashAnimation.ts DashPacing: no
 * input and no new lines for a while; a pointer move or a key takes it up again), the slice is
 * filled only in idle time and not while a pointer is pressed (it follows on release), each line
 * is coloured once per field (a drag's from fewer evaluated vertices, refined in idle time after
 * it), and the default colouring by speed costs no evaluation. The animation is a uniform per
 * frame (view/streamlineMaterial.ts): no re-solving, re-tracing or rebuilt buffers while the page
 * is idle.
 */
import type { Object3D } from 'three';
import type { Polyline } from '../api/types';
import {
  DashAnimation,
  DashPacing,
  GPU_PACING,
  SOFTWARE_PACING,
} from '../model/dashAnimation';
import {
  type LineColoring,
  ScalarProbe,
  coloringsFor,
  lineScalars,
  scalarInfo,
  scalarRange,
} from '../model/flowScalars';
import type { FlowViewSettings, FlowViewState } from '../model/flowViewSettings';
import { JetField } from '../model/jetField';
import { ScalarSlice, sliceGrid } from '../model/scalarSlice';
import type { TracerTrails } from '../model/tracerTrails';
import type { OverlayTarget, SolvedField } from './fieldOverlay';
import { type FlowLegend, legendNumber, maxSpeed } from './legend';
import type { SegmentColoring } from './segments';
import { SliceLayer } from './sliceLayer';
import type { StreamlineLayer } from './streamlineLayer';
import { TrailLayer } from './trailLayer';

/** The parts of the viewport the flow view draws with (view/viewport.ts). */
export interface FlowViewport {
  readonly streamlineLayer: StreamlineLayer;
  /** WebGL runs on the CPU (SwiftShader): every frame of the animation costs the page. */
  readonly softwareRendering?: boolean;
  addLayer(object: Object3D): void;
  setStreamlines(lines: readonly Polyline[]): unknown;
  prepareGestureDetail(): void;
  requestRender(): void;
}

/** The page's timers (injected in tests). */
export interface FlowClock {
  /** The time the frames' `nowMs` are on (ms). */
  now(): number;
  frame(work: (nowMs: number) => void): number;
  cancelFrame(handle: number): void;
  /** Run `work` when idle; `more()` says whether there is time left in this idle period. */
  idle(work: (more: () => boolean) => void): number;
  cancelIdle(handle: number): void;
}

export const pageClock: FlowClock = {
  now: () => performance.now(),
  frame: (work) => requestAnimationFrame(work),
  cancelFrame: (handle) => cancelAnimationFrame(handle),
  idle: (work) =>
    typeof requestIdleCallback === 'function'
      ? requestIdleCallback((deadline) => work(() => deadline.timeRemaining() > 3), {
          timeout: 500,
        })
      : window.setTimeout(() => {
          const end = performance.now() + 8;
          work(() => performance.now() < end);
        }, 30),
  cancelIdle: (handle) =>
    typeof cancelIdleCallback === 'function'
      ? cancelIdleCallback(handle)
      : window.clearTimeout(handle),
};

/** Slice cells along the longer side of the box. */
const SLICE_ALONG = 160;
/** Dash periods along the longer side of the box. */
const DASHES_ALONG = 28;
/** What counts as someone at the page: the animation of a page left alone holds (DashPacing). */
const INPUT_EVENTS = ['pointermove', 'pointerdown', 'keydown', 'wheel'] as const;
/**
 * Particle-vertex pairs the colouring of one field's lines may sum (at rest, and while a gesture
 * is on): past that only every k-th vertex is evaluated and the rest interpolated along its line.
 * A drag draws a new field every few frames, so its share is small; the lines it colours coarsely
 * are coloured again in full in idle time once the pointer is released.
 */
const LINE_PAIRS = 1_000_000;
const LINE_PAIRS_GESTURE = 4_000;

/** A line's scalar at its vertices, evaluated at every `every`-th one (interpolated between). */
interface LineValues {
  readonly values: Float32Array;
  readonly every: number;
}

export class FlowView {
  readonly slice = new SliceLayer();
  readonly trails = new TrailLayer();
  private solved: SolvedField | null = null;
  private field: JetField | null = null;
  private lines: readonly Polyline[] = [];
  private lineRange: [number, number] = [0, 0];
  private planeZ = 0;
  // a frame gap up to a few software-rendered intervals counts in full
  private readonly dashes = new DashAnimation({ period: 1, maxStep: 0.5 });
  private readonly pacing: DashPacing;
  private frameHandle: number | null = null;
  private gesture = false;
  private job: ScalarSlice | null = null;
  private shownSlice: ScalarSlice | null = null;
  private idleHandle: number | null = null;
  /**
   * The scalar of each line drawn for the current field and colouring: the session's batches
   * hand over the set so far, old lines and new, and the final set again; each line is
   * evaluated once.
   */
  private lineValues = new Map<Polyline, LineValues>();
  private valuesOf: { field: JetField; coloring: LineColoring } | null = null;
  /** The most vertices a set of the current field had, and of the field before (an estimate). */
  private fieldVertices = 0;
  private expectedVertices = 0;
  private refineHandle: number | null = null;
  /** Line vertices whose scalar was evaluated so far (a probe for the tests). */
  evaluatedVertices = 0;
  /** The slice's colour range, found when it was shown. */
  private shownRange: [number, number] | null = null;

  constructor(
    private readonly viewport: FlowViewport,
    private readonly root: HTMLElement,
    private readonly settings: FlowViewSettings,
    private readonly legend: FlowLegend,
    private readonly clock: FlowClock = pageClock,
    private readonly page: Document | null = typeof document === 'undefined' ? null : document,
  ) {
    this.pacing = new DashPacing(
      viewport.softwareRendering ? SOFTWARE_PACING : GPU_PACING,
      clock.now(),
    );
    viewport.addLayer(this.slice.object);
    viewport.addLayer(this.trails.object);
    const view = this.page?.defaultView;
    for (const type of INPUT_EVENTS)
      view?.addEventListener(type, this.onInput, { capture: true, passive: true });
    settings.events.on('changed', (state) => this.apply(state));
    // capture: before the tools and camera controls see the press
    root.addEventListener('pointerdown', () => this.setGesture(true), true);
    const release = () => this.setGesture(false);
    window.addEventListener('pointerup', release, true);
    window.addEventListener('pointercancel', release, true);
    this.page?.addEventListener('visibilitychange', () => this.syncAnimation());
    const reduced = this.page?.defaultView?.matchMedia?.('(prefers-reduced-motion: reduce)');
    if (reduced) {
      this.dashes.setPaused('reduced motion', reduced.matches);
      reduced.addEventListener?.('change', () => {
        this.dashes.setPaused('reduced motion', reduced.matches);
        this.syncAnimation();
      });
    }
    this.apply(settings.state);
  }

  /** The presenter's legend: the speed range of a set of lines, or the scalar's. */
  readonly legendTarget = {
    set: (lines: readonly Polyline[]) => this.showLineLegend(lines),
  };

  /** The newest solved particles (null: none). */
  setSolved(solved: SolvedField | null): void {
    const boxChanged =
      !solved ||
      !this.solved ||
      solved.dim !== this.solved.dim ||
      JSON.stringify(solved.bounds) !== JSON.stringify(this.solved.bounds);
    this.solved = solved;
    this.field = null;
    if (boxChanged) this.fitBox(); // restarts the slice too
    else this.restartSlice();
  }

  setPlaneZ(z: number): void {
    if (z === this.planeZ) return;
    this.planeZ = z;
    if (this.solved?.dim === 3) this.restartSlice();
  }

  /** The session's lines: coloured first, then drawn (the presenter's `lines`). */
  setStreamlines(lines: readonly Polyline[]): void {
    // the presenter hands the last batch's set again with `done`: coloured already
    const again = lines === this.lines && this.viewport.streamlineLayer.drawnLines === lines;
    this.lines = lines;
    if (!again) {
      this.viewport.streamlineLayer.setColoring(lines, this.coloringOf(lines));
      // a new picture of the flow: someone may be looking (it was asked for, a job finished)
      this.wake();
    }
    this.viewport.setStreamlines(lines);
    this.publish();
    this.syncAnimation();
  }

  prepareGestureDetail(): void {
    this.viewport.prepareGestureDetail();
  }

  /** The tracers' trails (view/fieldOverlay.ts), drawn while trails are on; null hides them. */
  setTrails(trails: TracerTrails | null, speeds?: ArrayLike<number>, maxSpeedSeen = 0): void {
    this.trails.set(this.settings.state.trails ? trails : null, speeds, maxSpeedSeen);
    this.write('flowTrails', String(this.trails.count));
  }

  private apply(state: FlowViewState): void {
    this.wake();
    const material = this.viewport.streamlineLayer.material;
    const { period, phase } = this.dashes;
    material.setDashes(state.dashes ? { period, phase } : null);
    this.dashes.setPaused('off', !(state.dashes && state.animate));
    this.applyDepthCue();
    this.recolor();
    this.restartSlice();
    if (!state.trails) this.trails.set(null);
    this.write('flowTrails', String(this.trails.count));
    this.syncAnimation();
    this.viewport.requestRender();
  }

  /** The colouring a line set is drawn in (null: by speed, the server's numbers). */
  private coloringOf(lines: readonly Polyline[]): SegmentColoring | null {
    const field = this.fieldNow();
    const coloring = this.effectiveColoring();
    if (coloring === 'speed' || !field || lines.length === 0) {
      this.lineRange = [0, maxSpeed(lines)];
      return null;
    }
    let vertices = 0;
    for (const line of lines) vertices += line.points.length;
    if (this.valuesOf?.field !== field || this.valuesOf.coloring !== coloring) {
      this.lineValues = new Map();
      this.valuesOf = { field, coloring };
      this.expectedVertices = this.fieldVertices;
      this.fieldVertices = 0;
    }
    this.fieldVertices = Math.max(this.fieldVertices, vertices);
    // the batches of a drag come in parts: its budget is spread over the whole set expected
    const expected = Math.max(vertices, this.expectedVertices);
    const probe = new ScalarProbe(field, coloring);
    const values = new Float32Array(vertices);
    let coarse = false;
    let o = 0;
    for (const line of lines) {
      const length = line.points.length;
      let known = this.lineValues.get(line);
      if (!known) {
        known = this.evaluate(probe, line, this.everyFor(length, expected, field.n, this.gesture));
        this.lineValues.set(line, known);
      }
      coarse ||= known.every > this.everyFor(length, expected, field.n, false);
      values.set(known.values, o);
      o += line.points.length;
    }
    const info = scalarInfo(coloring, field.dim);
    this.lineRange = scalarRange(values, vertices, info.signed, 0.99);
    if (coarse) this.scheduleRefine();
    return { values, range: this.lineRange, ramp: info.signed ? 'diverging' : 'speed' };
  }

  /** `line`'s scalar at every `every`-th vertex; past its length, once at its middle. */
  private evaluate(probe: ScalarProbe, line: Polyline, every: number): LineValues {
    const n = line.points.length;
    if (n > 1 && every >= n) {
      this.evaluatedVertices += 1;
      const values = new Float32Array(n).fill(probe.at(line.points[n >> 1]));
      return { values, every };
    }
    if (n > 0) this.evaluatedVertices += Math.floor((n - 1) / every) + ((n - 1) % every ? 2 : 1);
    return { values: lineScalars(probe, [line], every), every };
  }

  /**
   * Every how many vertices a line of `length` is evaluated when its set has `vertices` in all:
   * the budget's points shared by length (a line's ends bound its values, but a drag's share of
   * the tornado's long lines leaves some a single point, at the middle).
   */
  private everyFor(length: number, vertices: number, particles: number, gesture: boolean) {
    const budget = gesture ? LINE_PAIRS_GESTURE : LINE_PAIRS;
    if (vertices * particles <= budget || length < 2) return 1;
    const points = Math.max(1, Math.round(((budget / particles) * length) / vertices));
    if (points >= length) return 1;
    return points === 1 ? length : Math.ceil((length - 1) / (points - 1));
  }

  /**
   * The lines a gesture coloured coarsely, evaluated again at rest in idle time (not while a
   * pointer is pressed), then drawn in one rebuild.
   */
  private scheduleRefine(): void {
    if (this.gesture || this.refineHandle !== null) return;
    this.refineHandle = this.clock.idle((more) => {
      this.refineHandle = null;
      const field = this.fieldNow();
      const of = this.valuesOf;
      if (this.gesture || !field || !of || of.field !== field) return;
      const probe = new ScalarProbe(field, of.coloring);
      let vertices = 0;
      for (const line of this.lines) vertices += line.points.length;
      const expected = Math.max(vertices, this.expectedVertices);
      for (const line of this.lines) {
        const every = this.everyFor(line.points.length, expected, field.n, false);
        const known = this.lineValues.get(line);
        if (known && known.every <= every) continue;
        this.lineValues.set(line, this.evaluate(probe, line, every));
        if (!more()) {
          this.scheduleRefine();
          return;
        }
      }
      this.recolor();
      this.viewport.requestRender();
    });
  }

  /** The chosen colouring if it exists in this scene's dimension, else speed. */
  private effectiveColoring(): LineColoring {
    const chosen = this.settings.state.coloring;
    const dim = this.solved?.dim ?? 2;
    return coloringsFor(dim).includes(chosen) ? chosen : 'speed';
  }

  private recolor(): void {
    const layer = this.viewport.streamlineLayer;
    if (layer.drawnLines !== this.lines) return;
    layer.setColoring(this.lines, this.coloringOf(this.lines));
    this.showLineLegend(this.lines);
    this.publish();
  }

  private showLineLegend(lines: readonly Polyline[]): void {
    const coloring = this.effectiveColoring();
    const dim = this.solved?.dim ?? 2;
    const info = scalarInfo(coloring, dim);
    const range: [number, number] = coloring === 'speed' ? [0, maxSpeed(lines)] : this.lineRange;
    this.legend.setLines(
      lines.length === 0
        ? null
        : {
            label: info.label,
            range,
            ramp: info.signed ? 'diverging' : 'speed',
            tooltip:
              coloring === 'speed'
                ? 'Streamline colour: speed |u| relative to the fastest point drawn'
                : `Streamline colour: ${info.label} (values past the ends drawn at the ends)`,
          },
    );
  }

  private fieldNow(): JetField | null {
    const solved = this.solved;
    if (!this.field && solved && solved.particles.length > 0)
      this.field = new JetField(solved.particles, { dim: solved.dim, a: solved.a });
    return this.field;
  }

  /** Dash length and depth cue from the box. */
  private fitBox(): void {
    const bounds = this.solved?.bounds;
    if (bounds) {
      const extent = Math.max(...bounds.max.map((hi, i) => hi - bounds.min[i]));
      this.dashes.period = extent / DASHES_ALONG;
    }
    this.apply(this.settings.state);
  }

  private applyDepthCue(): void {
    const solved = this.solved;
    const on = this.settings.state.depthCue && solved?.dim === 3;
    this.viewport.streamlineLayer.setDepthCue(on ? solved.bounds : null);
    this.write('flowDepthCue', String(on));
  }

  // ---- the scalar slice

  private restartSlice(): void {
    if (this.idleHandle !== null) this.clock.cancelIdle(this.idleHandle);
    this.idleHandle = null;
    const scalar = this.settings.state.slice;
    const field = scalar === 'off' ? null : this.fieldNow();
    const solved = this.solved;
    if (!field || !solved || scalar === 'off') {
      this.job = null;
      this.shownSlice = null;
      this.shownRange = null;
      this.slice.set(null, 2);
      this.legend.setSlice(null);
      this.publish();
      return;
    }
    const z = solved.dim === 3 ? this.planeZ : 0;
    this.job = new ScalarSlice(field, scalar, sliceGrid(solved.bounds, SLICE_ALONG, z));
    this.scheduleSlice();
  }

  /** Fill the slice in idle time; not while a gesture is on (it follows on release). */
  private scheduleSlice(): void {
    if (this.gesture || this.idleHandle !== null || !this.job || this.job.done) return;
    this.idleHandle = this.clock.idle((more) => {
      this.idleHandle = null;
      const job = this.job;
      if (!job) return;
      job.fill(more);
      if (job.done) this.showSlice(job);
      else this.scheduleSlice();
      this.publish();
    });
  }

  private showSlice(job: ScalarSlice): void {
    const solved = this.solved;
    if (!solved) return;
    const info = scalarInfo(job.scalar, solved.dim);
    const range = job.range();
    const ramp = info.signed ? 'dark diverging' : 'speed';
    this.slice.set({ grid: job.grid, values: job.values, range, ramp }, solved.dim);
    this.shownSlice = job;
    this.shownRange = range;
    const where = solved.dim === 3 ? ` on the plane z = ${legendNumber(job.grid.z)}` : '';
    this.legend.setSlice({
      label: `slice: ${info.label}`,
      range,
      ramp,
      tooltip: `Scalar slice${where}, 99 % of its cells within the range`,
    });
    this.viewport.requestRender();
  }

  // ---- the dash animation

  private setGesture(on: boolean): void {
    if (on === this.gesture) return;
    this.gesture = on;
    // a software rasteriser's gesture frames are drawn smaller and up-scaled: cells, not blends
    this.slice.setNearest(on && this.viewport.softwareRendering === true);
    this.dashes.setPaused('gesture', on);
    this.syncAnimation();
    if (on && this.idleHandle !== null) {
      this.clock.cancelIdle(this.idleHandle);
      this.idleHandle = null;
    }
    if (on && this.refineHandle !== null) {
      this.clock.cancelIdle(this.refineHandle);
      this.refineHandle = null;
    }
    // released: the slice of the field on screen, and its lines in full
    if (!on) {
      this.scheduleSlice();
      if (this.valuesOf) this.scheduleRefine();
    }
  }

  /** Input on the page: the hold of an unattended page ends (cheap: every pointer move). */
  private readonly onInput = (): void => this.touched();

  private touched(): void {
    if (this.wake()) this.syncAnimation();
  }

  /** Someone is looking: the hold of an unattended page ends; whether the dashes were held
   *  (callers that sync the animation anyway call this instead of `touched`). */
  private wake(): boolean {
    this.pacing.touched(this.clock.now());
    if (!this.dashes.pausedBy('no input')) return false;
    this.dashes.setPaused('no input', false);
    return true;
  }

  /** Run the frame loop exactly while the dashes move. */
  private syncAnimation(): void {
    this.dashes.setPaused('hidden', this.page?.visibilityState === 'hidden');
    this.dashes.setPaused('no lines', this.lines.length === 0);
    const run = this.dashes.running;
    if (run && this.frameHandle === null) this.frameHandle = this.clock.frame(this.onFrame);
    if (!run && this.frameHandle !== null) {
      this.clock.cancelFrame(this.frameHandle);
      this.frameHandle = null;
    }
    this.publish();
  }

  private readonly onFrame = (now: number): void => {
    this.frameHandle = null;
    if (!this.dashes.running) return;
    const due = this.pacing.frame(now);
    if (due === 'hold') {
      this.dashes.setPaused('no input', true);
      this.publish();
      return;
    }
    this.frameHandle = this.clock.frame(this.onFrame);
    if (due === 'skip' || !this.dashes.frame(now)) return;
    this.viewport.streamlineLayer.material.setDashes({
      period: this.dashes.period,
      phase: this.dashes.phase,
    });
    this.write('flowPhase', this.dashes.phase.toPrecision(4));
    this.viewport.requestRender();
  };

  /** The state on the root, every batch of a drag: only what changed is written. */
  private publish(): void {
    const state = this.settings.state;
    const shown = this.shownSlice;
    const range = this.shownRange;
    this.write('flowColoring', this.effectiveColoring());
    this.write('flowLineRange', this.lineRange.map((x) => x.toPrecision(4)).join(','));
    this.write('flowDashes', String(state.dashes));
    this.write('flowAnimating', String(this.dashes.running));
    this.write('flowPaused', this.dashes.pausedFor.join(','));
    this.write('flowPhase', this.dashes.phase.toPrecision(4));
    this.write('flowSlice', shown ? shown.scalar : 'off');
    this.write('flowSliceRows', String(this.job?.rows ?? 0));
    this.write('flowSliceRange', range ? range.map((x) => x.toPrecision(4)).join(',') : '');
    this.write('flowSliceCentre', shown ? centreValue(shown).toPrecision(4) : '');
  }

  private write(name: string, value: string): void {
    if (this.root.dataset[name] !== value) this.root.dataset[name] = value;
  }
}

/** The slice's value in the cell nearest the middle of its plane (a probe for the tests). */
function centreValue(slice: ScalarSlice): number {
  const { nx, ny } = slice.grid;
  return slice.values[Math.floor(ny / 2) * nx + Math.floor(nx / 2)];
}

/** `target` with the dots' trails drawn by `flow` (the field overlay's target). */
export function withTrails(
  target: OverlayTarget,
  flow: Pick<FlowView, 'setTrails'>,
): OverlayTarget {
  return {
    setArrows: (samples) => target.setArrows(samples),
    setTracers: (points, speeds, maxSpeedSeen) => target.setTracers(points, speeds, maxSpeedSeen),
    setAnimation: (tick) => target.setAnimation(tick),
    setTrails: (trails, speeds, maxSpeedSeen) => flow.setTrails(trails, speeds, maxSpeedSeen),
  };
}
