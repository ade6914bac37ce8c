/**
 * Scene settings (Tweakpane): the kernel's a slider, the bounds, the drawing plane (3D: also the
 * slice of the arrows), what is drawn (particle dots, sigma discs, momentum arrows and frames:
 * view settings kept across scenes; arrows, tracers), grid snap, the interactive resolution (a
 * view setting), the 2D smoke preview, New 2D / New 3D. Numbers are typed exactly
 * (panels/typedNumber.ts).
 */
import type { ButtonApi } from '@tweakpane/core';
import { Pane } from 'tweakpane';
import type { EditorDocument } from '../model/document';
import { SetBoundsCommand } from '../model/commands/setBounds';
import { SetKernelACommand } from '../model/commands/setKernelA';
import type { History } from '../model/history';
import type { SnapSettings } from '../interaction/snapping';
import {
  type GlyphKind,
  INTERACTIVE_RESOLUTIONS,
  type InteractiveResolution,
  type ViewSettings,
} from '../model/viewSettings';
import { bind, bindNumber, type NumberField, note, runEdit } from './paneTools';
import { positionRange } from './typedNumber';

/** The glyph toggles: the view setting, the row's label and what it says. */
const GLYPH_ROWS: readonly { kind: GlyphKind; label: string; tooltip: string }[] = [
  { kind: 'dots', label: 'particle dots', tooltip: 'Draw a dot at every particle' },
  {
    kind: 'sigma',
    label: 'sigma discs',
    tooltip: 'Draw the faint disc (3D: sphere) of radius sigma around every particle',
  },
  {
    kind: 'arrows',
    label: 'momentum arrows',
    tooltip: 'Draw the momentum (free) or target velocity (constrained) of every particle',
  },
  {
    kind: 'frames',
    label: 'show frames',
    tooltip: 'Draw the local frame (T red, N green, B blue) of every generated particle',
  },
];
/** Hidden glyphs are still drawn for the selected and hovered particles. */
const GLYPH_NOTE =
  'Hidden, and past a few hundred particles the discs and arrows, are drawn only for the ' +
  'selected and hovered particles.';

export interface ScenePanelOptions {
  /** Start a new, empty scene of dimension `dim` (explicit: not a view toggle). */
  onNew(dim: 2 | 3): void;
  /** The 3D drawing plane moved to z. */
  onPlaneZ(z: number): void;
  /** Show or hide the local frames of the generators' particles. */
  onShowFrames(show: boolean): void;
  /** Show or hide the arrow glyphs (2D: over the box; 3D: on the drawing plane). */
  onShowArrows?(show: boolean): void;
  /** Start or stop the animated tracer dots. */
  onShowTracers?(show: boolean): void;
  /** Grid snap settings (also toggled with G); the panel shows and edits them. */
  snap?: SnapSettings;
  /** The user's view settings (interactive resolution); the panel shows and edits them. */
  view?: ViewSettings;
  /** The smoke preview (app/smokePreview.ts, 2D and 3D): a folder of its own. */
  smoke?: SmokeControls;
  /** Switch to the smoke tool (clicks in the box place puffs). */
  onSmokeTool?(): void;
  onError(message: string): void;
}

/** What the panel shows and drives of the smoke preview. */
export interface SmokeControls {
  readonly state: {
    readonly enabled: boolean;
    readonly playing: boolean;
    readonly emitter: boolean;
  };
  readonly events: {
    on(type: 'changed', listener: (state: SmokeControls['state']) => void): () => void;
  };
  setEnabled(on: boolean): void;
  togglePlay(): void;
  reset(): void;
  /** A puff at the box centre. */
  puff(): boolean;
  setEmitterEnabled(on: boolean): void;
}

export class ScenePanel {
  private pane: Pane | null = null;
  private readonly paneRoot = document.createElement('div');
  private readonly params = {
    a: 1,
    minX: 0,
    minY: 0,
    minZ: 0,
    maxX: 1,
    maxY: 1,
    maxZ: 1,
    planeZ: 0,
    frames: false,
    dots: true,
    sigma: true,
    momentumArrows: true,
    arrows: false,
    tracers: false,
    snap: false,
    snapStep: 0.25,
    interactiveResolution: 'auto' as InteractiveResolution,
    smoke: false,
    emitter: false,
  };
  private playButton: ButtonApi | null = null;
  private dim: 2 | 3 | 0 = 0;
  private syncing = false;
  private readonly stops: (() => void)[] = [];
  private readonly kernelNote: HTMLElement;
  private fields: NumberField[] = [];

  constructor(
    root: HTMLElement,
    private readonly doc: EditorDocument,
    private readonly history: History,
    private readonly options: ScenePanelOptions,
  ) {
    root.setAttribute('aria-label', 'scene settings');
    root.appendChild(this.paneRoot);
    this.kernelNote = note(root, 'kernel-note');
    this.stops.push(doc.events.on('changed', () => this.update()));
    const snap = options.snap;
    if (snap) {
      Object.assign(this.params, { snap: snap.enabled, snapStep: snap.step });
      this.stops.push(
        snap.events.on('changed', ({ enabled, step }) => {
          Object.assign(this.params, { snap: enabled, snapStep: step });
          this.refresh();
        }),
      );
    }
    const smoke = options.smoke;
    if (smoke) {
      this.stops.push(
        smoke.events.on('changed', (state) => {
          this.showSmoke(state);
          this.refresh();
        }),
      );
    }
    const view = options.view;
    if (view) {
      this.showView(view);
      this.stops.push(
        view.events.on('changed', () => {
          this.showView(view);
          this.refresh();
        }),
      );
    }
    this.update();
  }

  dispose(): void {
    for (const stop of this.stops) stop();
    this.pane?.dispose();
  }

  private update(): void {
    const { scene } = this.doc;
    const [minX, minY, minZ = 0] = scene.bounds.min;
    const [maxX, maxY, maxZ = 0] = scene.bounds.max;
    const shown = { a: scene.kernel.a, minX, minY, minZ, maxX, maxY, maxZ };
    const kernelText =
      scene.kernel.a === 1
        ? 'a = 1: divergence-free kernel'
        : scene.kernel.a === 0
          ? 'a = 0: plain Gaussian kernel (not divergence-free)'
          : `a = ${scene.kernel.a}: a blend, not divergence-free`;
    if (this.kernelNote.textContent !== kernelText) this.kernelNote.textContent = kernelText;
    // most changes (every step of a drag) touch neither the kernel nor the box: no pane refresh,
    // nothing for the page to lay out again (the pane may show a value its slider is setting)
    const same = (Object.keys(shown) as (keyof typeof shown)[]).every(
      (k) => this.params[k] === shown[k],
    );
    if (same && scene.dim === this.dim && this.pane) return;
    Object.assign(this.params, shown);
    if (scene.dim !== this.dim || !this.pane) {
      this.dim = scene.dim;
      this.params.planeZ = 0;
      this.options.onPlaneZ(0);
      this.build();
      return;
    }
    this.refresh();
  }

  private showView(view: ViewSettings): void {
    const { glyphs } = view;
    Object.assign(this.params, {
      interactiveResolution: view.interactiveResolution,
      dots: glyphs.dots,
      sigma: glyphs.sigma,
      momentumArrows: glyphs.arrows,
      frames: glyphs.frames,
    });
  }

  private showSmoke(state: SmokeControls['state']): void {
    Object.assign(this.params, { smoke: state.enabled, emitter: state.emitter });
    if (this.playButton) this.playButton.title = state.playing ? 'Pause' : 'Play';
  }

  private refresh(): void {
    if (!this.pane) return;
    for (const field of this.fields) field.fit();
    this.syncing = true;
    this.pane.refresh();
    this.syncing = false;
  }

  private run(make: () => SetKernelACommand | SetBoundsCommand, last: boolean): void {
    try {
      runEdit(this.doc, this.history, () => this.history.execute(make()), last);
    } catch (error) {
      this.options.onError((error as Error).message);
      this.update();
    }
  }

  private setSnapStep(snap: SnapSettings, step: number): void {
    try {
      snap.setStep(step);
    } catch (error) {
      this.options.onError((error as Error).message);
      this.params.snapStep = snap.step;
      this.refresh();
    }
  }

  private build(): void {
    this.pane?.dispose();
    const pane = new Pane({ container: this.paneRoot, title: `Scene (${this.dim}D)` });
    this.pane = pane;
    const p = this.params;
    const sync = () => this.syncing;
    this.fields = [];
    const number = (
      parent: Parameters<typeof bindNumber>[0],
      key: keyof typeof p,
      params: Parameters<typeof bindNumber>[3],
      onChange: (value: number, last: boolean) => void,
    ) => this.fields.push(bindNumber(parent, p, key, params, onChange, sync));
    number(
      pane,
      'a',
      {
        label: 'kernel a',
        range: () => ({ min: 0, max: 1 }),
        tooltip:
          'Kernel blend: 1 = divergence-free, 0 = plain Gaussian (watch max |div u| in the report)',
      },
      (a, last) => this.run(() => new SetKernelACommand(this.doc, a), last),
    );
    const bounds = pane.addFolder({ title: 'Bounds', expanded: false });
    const axes = this.dim === 2 ? (['X', 'Y'] as const) : (['X', 'Y', 'Z'] as const);
    const box = () => ({ min: axes.map((a) => p[`min${a}`]), max: axes.map((a) => p[`max${a}`]) });
    for (const side of ['min', 'max'] as const) {
      for (const a of axes) {
        number(bounds, `${side}${a}`, { label: `${side} ${a.toLowerCase()}` }, () =>
          this.run(() => new SetBoundsCommand(this.doc, box()), true),
        );
      }
    }
    if (this.dim === 3) {
      number(
        pane,
        'planeZ',
        {
          label: 'drawing plane z',
          range: () => positionRange(this.doc.scene.bounds, 2),
          tooltip: 'Clicks in 3D add particles and control points on the plane z = this value',
        },
        (z) => this.options.onPlaneZ(z),
      );
    }
    this.buildGlyphToggles(pane);
    const { onShowArrows, onShowTracers, snap } = this.options;
    const slice = this.dim === 3 ? ' on the drawing plane (the slice)' : ' over the box';
    if (onShowArrows)
      bind(
        pane,
        p,
        'arrows',
        {
          label: 'arrows',
          tooltip: `Velocity arrows on a grid${slice}: length and colour by speed`,
        },
        (show) => onShowArrows(show),
        sync,
      );
    if (onShowTracers)
      bind(
        pane,
        p,
        'tracers',
        {
          label: 'tracers',
          tooltip:
            'Animated dots carried by the solved field (computed in the browser); they start ' +
              'again when they leave the box or age',
        },
        (show) => onShowTracers(show),
        sync,
      );
    if (snap) {
      bind(
        pane,
        p,
        'snap',
        { label: 'grid snap', tooltip: 'Snap placed points and drags to the grid (G)' },
        (on) => snap.setEnabled(on),
        sync,
      );
      number(
        pane,
        'snapStep',
        {
          label: 'snap step',
          rule: { positive: true },
          range: () => ({ min: 0.01, max: 5 }),
          tooltip: 'Grid spacing of the snap, in scene units',
        },
        (step) => this.setSnapStep(snap, step),
      );
    }
    const view = this.options.view;
    if (view) {
      const choices = Object.fromEntries(INTERACTIVE_RESOLUTIONS.map((r) => [r, r]));
      bind(
        pane,
        p,
        'interactiveResolution',
        {
          label: 'interactive resolution',
          options: choices,
          tooltip:
            'Resolution of the picture while dragging or moving the camera (sharp again on ' +
              'release). auto: at most 1 pixel per CSS pixel, and fewer on a software renderer; ' +
                'full: never lowered; 1/2, 1/4: of the full resolution. Lowered, the streamlines ' +
                  'are simplified, and on a software renderer a dense set shows every k-th line',
        },
        (r) => view.setInteractiveResolution(r),
        sync,
      );
    }
    this.buildSmoke(pane);
    pane.addButton({ title: 'New 2D scene' }).on('click', () => this.options.onNew(2));
    pane.addButton({ title: 'New 3D scene' }).on('click', () => this.options.onNew(3));
  }

  /**
   * Particle dots, sigma discs, momentum arrows and frames, each on its own: view settings when
   * the panel has them (remembered across scenes and reloads), else frames only.
   */
  private buildGlyphToggles(pane: Pane): void {
    const p = this.params;
    const sync = () => this.syncing;
    const view = this.options.view;
    if (!view) {
      const frames = GLYPH_ROWS.find((r) => r.kind === 'frames')!;
      bind(pane, p, 'frames', frames, (show) => this.options.onShowFrames(show), sync);
      return;
    }
    const folder = pane.addFolder({ title: 'Glyphs', expanded: true });
    const keys = { dots: 'dots', sigma: 'sigma', arrows: 'momentumArrows', frames: 'frames' };
    for (const row of GLYPH_ROWS) {
      bind(
        folder,
        p,
        keys[row.kind] as 'dots',
        { label: row.label, tooltip: `${row.tooltip}. ${GLYPH_NOTE}` },
        (show) => view.setGlyph(row.kind, show),
        sync,
      );
    }
  }

  /** Smoke on / off, play / pause, reset, puffs and the emitter. */
  private buildSmoke(pane: Pane): void {
    const smoke = this.options.smoke;
    this.playButton = null;
    if (!smoke) return;
    const p = this.params;
    const sync = () => this.syncing;
    this.showSmoke(smoke.state); // before the rows read the params
    const folder = pane.addFolder({ title: 'Smoke preview', expanded: true });
    bind(
      folder,
      p,
      'smoke',
      {
        label: 'smoke',
        tooltip:
          'A puff of smoke carried by the solved field (computed in the browser), to see where ' +
            'the flow takes things over time',
      },
      (on) => smoke.setEnabled(on),
      sync,
    );
    this.playButton = folder.addButton({ title: smoke.state.playing ? 'Pause' : 'Play' });
    this.playButton.element.title =
      'Play or pause the smoke (the view animates only while it plays)';
    this.playButton.on('click', () => smoke.togglePlay());
    const button = (title: string, tooltip: string, run: () => void) => {
      const b = folder.addButton({ title });
      b.element.title = tooltip;
      b.on('click', run);
    };
    button('Reset smoke', 'Clear all the smoke (the emitter keeps emitting)', () => smoke.reset());
    button('Puff at centre', 'Add a puff of smoke at the centre of the box', () => smoke.puff());
    const tool = this.options.onSmokeTool;
    if (tool)
      button('Puff tool (S)', 'Click in the box to place puffs where you want them', tool);
    bind(
      folder,
      p,
      'emitter',
      {
        label: 'emitter',
        tooltip: 'Keep adding smoke at the last puff (or the box centre) while it plays',
      },
      (on) => smoke.setEmitterEnabled(on),
      sync,
    );
  }
}
