/**
 * The Motion panel: the dynamics player (Run dynamics with a duration, steps and blend, then
 * Play / Pause / Step / Reset, a frame slider and the energy) and the keyframe timeline (Add key
 * at the current time, the keys, Play keys, a time to scrub, loop and interpolation). Keys are
 * stored in the scene document's `timeline` through the history, so they undo, autosave and
 * export with the scene. Publishes the player's state on its root for the browser tests:
 * data-source, data-playing, data-frame, data-frames, data-time, data-energy, data-keys, and
 * while a stroke is drawn data-stroke-particles (the brushed particle and its scatter).
 * "Deformed grid" shows a lattice carried by the field while a stroke is drawn and while the
 * motion plays (thesis Fig. 4.1), fresh at each stroke. The brush's options
 * (panels/brushControls.ts): b, sigma, a 0-jet or a 1-jet with a template, and a scatter of N
 * interacting particles, shown as dots while the stroke is drawn (model/brushPreview.ts) and
 * keyed (model/brushKeys.ts).
 */
import { ApiError } from '../api/errors';
import type { DynamicsClient } from '../api/dynamicsClient';
import type { DynamicsPlayer, MotionState, Scenery } from '../app/dynamicsPlayer';
import { ReplaceSceneCommand } from '../model/commands/replaceScene';
import type { EditorDocument, JetfieldScene } from '../model/document';
import type { FieldParticle } from '../model/jetField';
import type { History } from '../model/history';
import {
  type Interpolation,
  type KeyedState,
  sortedKeys,
  statesOfParticles,
  timelineOf,
  withKey,
  withoutKey,
  withTimelineOptions,
} from '../model/keyframes';
import { brushTimeline } from '../model/brushKeys';
import { StrokePreview } from '../model/brushPreview';
import type { StrokeSample } from '../model/brushStroke';
import { button, h, labelled, replaceChildren } from '../view/dom';
import { BrushControls } from './brushControls';

/** A brush that records one stroke, then hands it over (app/brushRecorder.ts). */
export interface Brush {
  arm(): void;
  disarm(): void;
  readonly armed: boolean;
}

/** The lattice carried by the flow (app/flowGridDriver.ts). */
export interface DeformedGrid {
  readonly shown: boolean;
  reset(scenery: Scenery): void;
  setField(particles: readonly FieldParticle[] | null, scenery: Scenery): void;
  setRunning(running: boolean): void;
  hide(): void;
}

export interface TimelinePanelOptions {
  notify(message: string, kind?: 'info' | 'error'): void;
  /** Makes the brush whose stroke becomes keyframes, `onDraw` seeing it as drawn (absent: none). */
  brush?(
    onStroke: (samples: StrokeSample[]) => void,
    onDraw: (samples: readonly StrokeSample[]) => void,
  ): Brush;
  flowGrid?: DeformedGrid;
}

const number = (doc: Document, name: string, value: number, attrs: Record<string, string> = {}) =>
  h(doc, 'input', { type: 'number', name, value, step: 'any', 'data-testid': name, ...attrs });

const fmt = (x: number) =>
  Math.abs(x) >= 1e4 || (x !== 0 && Math.abs(x) < 1e-3) ? x.toExponential(3) : x.toFixed(3);

/** The scene without its timeline, for telling a design change from a change of keys. */
const designOf = (scene: JetfieldScene) => {
  const { timeline: _, ...rest } = scene as JetfieldScene & { timeline?: unknown };
  return JSON.stringify(rest);
};

export class TimelinePanel {
  readonly element: HTMLElement;
  private readonly duration: HTMLInputElement;
  private readonly steps: HTMLInputElement;
  private readonly blend: HTMLInputElement;
  private readonly runButton: HTMLButtonElement;
  private readonly slider: HTMLInputElement;
  private readonly readout: HTMLElement;
  private readonly keyTime: HTMLInputElement;
  private readonly keyList: HTMLElement;
  private readonly loop: HTMLInputElement;
  private readonly interpolation: HTMLSelectElement;
  private designed: FieldParticle[] = [];
  private design: string;
  private pending: AbortController | null = null;
  private readonly brush: Brush | null;
  private readonly brushControls: BrushControls;
  private readonly gridToggle: HTMLInputElement;
  /** A stroke is being drawn. */
  private drawing = false;
  /** What the stroke being drawn moves (null: none, or its options did not read). */
  private stroke: StrokePreview | null = null;

  constructor(
    doc: Document,
    private readonly editor: EditorDocument,
    private readonly history: History,
    private readonly player: DynamicsPlayer,
    private readonly client: DynamicsClient,
    private readonly options: TimelinePanelOptions,
  ) {
    this.duration = number(doc, 'motion-duration', 2, { min: '0', 'aria-label': 'Duration' });
    this.steps = number(doc, 'motion-steps', 120, { min: '1', step: '1', 'aria-label': 'Steps' });
    this.blend = number(doc, 'motion-blend', 0, { min: '0', max: '1', 'aria-label': 'Blend b' });
    this.runButton = button(doc, 'Run dynamics', () => void this.runDynamics(), {
      'data-testid': 'motion-run',
      title: 'Move the solved particles by their Hamiltonian dynamics (one shared sigma)',
    });
    this.slider = h(doc, 'input', {
      type: 'range', min: 0, max: 0, step: 1, value: 0, name: 'motion-frame',
      'data-testid': 'motion-frame', 'aria-label': 'Frame',
    });  // prettier-ignore
    this.slider.addEventListener('input', () => this.seek(Number(this.slider.value)));
    this.readout = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'motion-readout' }, 'No motion');
    this.keyTime = number(doc, 'key-time', 0, { 'aria-label': 'Key time' });
    this.keyList = h(doc, 'ul', { class: 'jf-key-list', 'data-testid': 'key-list' });
    this.loop = h(doc, 'input', { type: 'checkbox', name: 'key-loop', 'data-testid': 'key-loop' });
    this.loop.addEventListener('change', () => this.setOptions({ loop: this.loop.checked }));
    this.interpolation = h(
      doc, 'select', { name: 'key-interpolation', 'data-testid': 'key-interpolation' },
      h(doc, 'option', { value: 'bezier' }, 'Bezier'),
      h(doc, 'option', { value: 'linear' }, 'Linear'),
    );  // prettier-ignore
    this.interpolation.addEventListener('change', () =>
      this.setOptions({ interpolation: this.interpolation.value as Interpolation }),
    );
    const control = (label: string, testId: string, act: () => void) =>
      button(doc, label, act, { 'data-testid': testId });
    this.brush = options.brush
      ? options.brush((samples) => this.onStroke(samples), (samples) => this.onDraw(samples))
      : null;
    this.gridToggle = h(doc, 'input', {
      type: 'checkbox', name: 'motion-grid', 'data-testid': 'motion-grid',
    });  // prettier-ignore
    this.gridToggle.checked = true;
    this.gridToggle.addEventListener('change', () => this.followPlayer(this.player.state));
    this.brushControls = new BrushControls(
      doc,
      control('Brush stroke', 'brush-arm', () => this.armBrush()),
    );
    this.element = h(
      doc,
      'section',
      { class: 'jf-motion-panel', 'data-testid': 'motion-panel', 'aria-label': 'Motion' },
      h(doc, 'h2', {}, 'Motion'),
      h(doc, 'div', { class: 'jf-row' }, labelled(doc, 'T ', this.duration),
        labelled(doc, 'steps ', this.steps), labelled(doc, 'b ', this.blend)),  // prettier-ignore
      h(doc, 'div', { class: 'jf-row' }, this.runButton),
      h(doc, 'div', { class: 'jf-row' },
        control('Play', 'motion-play', () => this.player.play()),
        control('Pause', 'motion-pause', () => this.player.pause()),
        control('Step', 'motion-step', () => this.player.step()),
        control('Reset', 'motion-reset', () => this.player.reset())),  // prettier-ignore
      h(doc, 'div', { class: 'jf-row' }, this.slider),
      this.readout,
      options.flowGrid
        ? h(doc, 'div', { class: 'jf-row' }, labelled(doc, 'Deformed grid ', this.gridToggle))
        : null,
      h(doc, 'h3', {}, 'Keyframes'),
      h(doc, 'div', { class: 'jf-row' }, labelled(doc, 't ', this.keyTime),
        control('Add key', 'key-add', () => this.addKey()),
        control('Play keys', 'key-play', () => this.playKeys())),  // prettier-ignore
      h(doc, 'div', { class: 'jf-row' }, labelled(doc, 'Loop ', this.loop), this.interpolation),
      ...(this.brush ? this.brushControls.rows : []),
      this.keyList,
    );
    this.design = designOf(editor.scene);
    editor.events.on('changed', ({ scene }) => this.onScene(scene));
    player.events.on('changed', (state) => {
      this.show(state);
      this.followPlayer(state);
    });
    this.showKeys(editor.scene);
    this.show(player.state);
  }

  /** The designed (solved) particles, as the session last answered. */
  setDesigned(particles: readonly FieldParticle[]): void {
    this.designed = [...particles];
  }

  private scenery(scene: JetfieldScene): Scenery {
    return { dim: scene.dim, a: scene.kernel.a, bounds: scene.bounds };
  }

  /** The blend b the dynamics run with (a sequence export of the dynamics uses it too). */
  get dynamicsBlend(): number {
    const b = Number(this.blend.value);
    return Number.isFinite(b) ? b : 0;
  }

  private async runDynamics(): Promise<void> {
    this.pending?.abort();
    const pending = new AbortController();
    this.pending = pending;
    const scene = this.editor.scene;
    this.runButton.disabled = true;
    this.options.notify('Running the dynamics…');
    try {
      const run = await this.client.run(
        {
          scene,
          duration: Number(this.duration.value),
          steps: Math.round(Number(this.steps.value)),
          blend: Number(this.blend.value),
        },
        pending.signal,
      );
      if (pending.signal.aborted) return;
      this.player.loadRun(run, this.scenery(scene));
      const drift = run.energySummary.relativeDrift;
      const warned = run.warnings.length ? `; ${run.warnings.join('; ')}` : '';
      const frames = `${run.t.length} frames`;
      this.options.notify(`${frames}; energy drift ${drift.toExponential(2)}${warned}`);
    } catch (error) {
      if (pending.signal.aborted) return;
      const message = error instanceof ApiError ? error.describe() : String(error);
      this.options.notify(`The dynamics did not run: ${message}`, 'error');
    } finally {
      if (this.pending === pending) this.pending = null;
      this.runButton.disabled = false;
    }
  }

  private seek(value: number): void {
    const state = this.player.state;
    if (state.source === 'run') this.player.seekFrame(value);
    else if (state.source === 'timeline') this.player.seekTime(value);
  }

  /** The states shown now: the motion's frame, or the designed particles. */
  private currentStates(): KeyedState[] {
    const state = this.player.state;
    return statesOfParticles(state.source ? this.player.shownParticles() : this.designed);
  }

  private addKey(): void {
    const time = Number(this.keyTime.value);
    if (!Number.isFinite(time)) {
      this.options.notify(`key time must be a number, got ${this.keyTime.value}`, 'error');
      return;
    }
    const states = this.currentStates();
    if (states.length === 0) {
      this.options.notify('No solved particles to key yet: wait for the solve', 'error');
      return;
    }
    const old = timelineOf(this.editor.scene);
    if (old && old.keys[0].particles.length !== states.length) {
      this.options.notify(
        `this key has ${states.length} particles, the timeline's keys ` +
          `${old.keys[0].particles.length}: every key holds the same particles`,
        'error',
      );
      return;
    }
    const scene = withKey(this.editor.scene, time, states);
    this.replace(scene, `Add key at t = ${time}`);
    this.keyTime.value = String(time + 1);
  }

  private armBrush(): void {
    if (!this.brush) return;
    this.brush.arm();
    this.options.notify('Brush: drag in the view; the stroke becomes keyframes');
  }

  /**
   * A stroke being drawn: the grid starts afresh at its first sample, then follows the field of
   * the designed particles, the brush particle at the stroke's end (its momentum blended toward
   * the stroke's velocity) and the scatter moving with them; their dots follow too.
   */
  private onDraw(samples: readonly StrokeSample[]): void {
    const scenery = this.scenery(this.editor.scene);
    const last = samples[samples.length - 1];
    if (samples.length === 1 || !this.drawing) {
      this.drawing = true;
      this.player.pause();
      try {
        const settings = this.brushControls.read();
        this.stroke = new StrokePreview(last, this.designed, { ...settings, scenery });
      } catch {
        this.stroke = null; // the stroke's end names the bad option
      }
      const grid = this.options.flowGrid;
      if (grid && this.gridToggle.checked && this.stroke) {
        grid.reset(scenery);
        grid.setRunning(true);
      }
    } else {
      try {
        this.stroke?.add(last);
      } catch {
        this.stroke = null; // blew up: the keys at the stroke's end say so
      }
    }
    const stroke = this.stroke;
    if (!stroke) return;
    const moving = [stroke.brushed, ...stroke.scattered];
    this.element.dataset.strokeParticles = String(moving.length);
    this.player.preview(moving.map((p) => p.position));
    const grid = this.options.flowGrid;
    if (grid && this.gridToggle.checked) grid.setField(stroke.particles(), scenery);
  }

  /** The grid runs while the motion plays (fresh if it was not shown) and holds still after. */
  private followPlayer(state: MotionState): void {
    const grid = this.options.flowGrid;
    if (!grid || this.drawing) return;
    if (!this.gridToggle.checked || state.source === null) {
      grid.hide();
      return;
    }
    if (!state.playing) {
      grid.setRunning(false);
      return;
    }
    const scenery = this.scenery(this.editor.scene);
    if (!grid.shown) grid.reset(scenery);
    grid.setField(this.player.shownParticles(), scenery);
    grid.setRunning(true);
  }

  /**
   * The stroke as keys from the key time on: the brush particle (with its mu), its scatter and
   * the others held still.
   */
  private onStroke(samples: StrokeSample[]): void {
    this.drawing = false; // the grid goes on with the keys' motion, played below
    this.stroke = null;
    delete this.element.dataset.strokeParticles;
    try {
      const timeline = brushTimeline(samples, statesOfParticles(this.designed), {
        ...this.brushControls.read(),
        start: Number(this.keyTime.value) || 0,
        scenery: this.scenery(this.editor.scene),
      });
      const replaced = timelineOf(this.editor.scene) !== null;
      const scene = { ...this.editor.scene, timeline } as JetfieldScene;
      this.replace(scene, 'Brush stroke');
      const note = replaced ? ' (the previous keys replaced)' : '';
      const n = timeline.keys[0].particles.length - this.designed.length;
      const moved = n > 1 ? ` moving ${n} particles` : '';
      this.options.notify(`The stroke became ${timeline.keys.length} keys${moved}${note}`);
      this.player.loadTimeline(timeline, this.scenery(scene));
      this.player.play();
    } catch (error) {
      this.options.notify(String((error as Error).message), 'error');
      this.player.preview(null);
      this.followPlayer(this.player.state);
    }
  }

  private playKeys(): void {
    const timeline = timelineOf(this.editor.scene);
    if (!timeline) {
      this.options.notify('No keys yet: Add key first', 'error');
      return;
    }
    this.player.loadTimeline(timeline, this.scenery(this.editor.scene));
    this.player.play();
  }

  private setOptions(options: { loop?: boolean; interpolation?: Interpolation }): void {
    if (!timelineOf(this.editor.scene)) return;
    this.replace(withTimelineOptions(this.editor.scene, options), 'Timeline options');
  }

  private replace(scene: JetfieldScene, label: string): void {
    try {
      this.history.execute(new ReplaceSceneCommand(this.editor, scene, { label }));
    } catch (error) {
      this.options.notify(String((error as Error).message), 'error');
    }
  }

  private onScene(scene: JetfieldScene): void {
    const design = designOf(scene);
    const changed = design !== this.design;
    this.design = design;
    const state = this.player.state;
    if (changed) this.player.clear();
    else if (state.source === 'timeline') {
      const timeline = timelineOf(scene);
      if (timeline) this.player.loadTimeline(timeline, this.scenery(scene), state.time);
      else this.player.clear();
    }
    this.showKeys(scene);
  }

  private showKeys(scene: JetfieldScene): void {
    const timeline = timelineOf(scene);
    const doc = this.element.ownerDocument;
    const keys = timeline ? sortedKeys(timeline) : [];
    this.element.dataset.keys = String(keys.length);
    this.loop.checked = timeline?.loop ?? false;
    this.interpolation.value = timeline?.interpolation ?? 'bezier';
    replaceChildren(
      this.keyList,
      ...keys.map((k) =>
        h(doc, 'li', { 'data-testid': 'key-item', 'data-time': k.time },
          button(doc, `t = ${k.time}`, () => this.scrubTo(k.time), { title: 'Show this key' }),
          button(doc, '×', () => this.replace(withoutKey(this.editor.scene, k.time), 'Remove key'),
            { title: 'Remove this key', 'aria-label': `Remove the key at t = ${k.time}` })),
      ),
    );  // prettier-ignore
  }

  private scrubTo(time: number): void {
    const timeline = timelineOf(this.editor.scene);
    if (!timeline) return;
    this.player.loadTimeline(timeline, this.scenery(this.editor.scene), time);
  }

  private show(state: MotionState): void {
    const root = this.element.dataset;
    root.source = state.source ?? 'none';
    root.playing = String(state.playing);
    root.frame = String(state.frame);
    root.frames = String(state.frames);
    root.time = String(state.time);
    root.energy = state.energy === null ? '' : String(state.energy);
    if (state.source === 'run') {
      this.slider.step = '1';
      this.slider.min = '0';
      this.slider.max = String(state.frames - 1);
      this.slider.value = String(state.frame);
    } else if (state.source === 'timeline') {
      this.slider.step = 'any';
      this.slider.min = String(state.start);
      this.slider.max = String(state.end);
      this.slider.value = String(state.time);
    }
    this.slider.disabled = state.source === null;
    this.readout.textContent =
      state.source === 'run'
        ? `frame ${state.frame} / ${state.frames - 1}, t = ${fmt(state.time)}, ` +
          `energy ${fmt(state.energy ?? 0)}${state.playing ? ' (playing)' : ''}`
        : state.source === 'timeline'
          ? `keys: t = ${fmt(state.time)} of ${fmt(state.start)}..${fmt(state.end)}` +
            (state.playing ? ' (playing)' : '')
          : 'No motion: Run dynamics, or Play keys';
  }
}
