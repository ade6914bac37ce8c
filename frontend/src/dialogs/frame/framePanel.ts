/**
 * The frame backdrop's panel: Load frame (NPZ read in the browser; VTI, VDB through the
 * server), the edit time T (a slider and its number), Before (the frame as loaded) and the
 * preview's diagnostics, mass change and largest displacement. Publishes the backdrop's state on
 * its root for the browser tests: data-loaded, data-quality, data-builds, data-time,
 * data-before, data-centroid, data-mass-change, data-max-displacement.
 */
import './frame.css';
import type { DeformationsClient } from '../../api/deformationsClient';
import type { BackdropState, FrameBackdrop } from '../../app/frameBackdrop';
import { button, h, labelled } from '../../view/dom';
import { FRAME_ACCEPT, type FrameFile, frameFormatOf, readFrameFile } from './frameFile';

export interface FramePanelOptions {
  /** Status line message (text only). */
  notify(message: string, kind?: 'info' | 'error'): void;
  /** Reads VTI and VDB frames (uploaded, their density read back); NPZ needs none. */
  readonly server?: Pick<DeformationsClient, 'uploadFrame' | 'preview'>;
}

/** T's slider range; the number field takes any finite value. */
const T_MIN = -5;
const T_MAX = 5;

export class FramePanel {
  readonly element: HTMLElement;
  private readonly input: HTMLInputElement;
  private readonly title: HTMLElement;
  private readonly controls: HTMLElement;
  private readonly slider: HTMLInputElement;
  private readonly number: HTMLInputElement;
  private readonly beforeBox: HTMLInputElement;
  private readonly diagnostics: HTMLElement;
  private readonly note: HTMLElement;
  private file: FrameFile | null = null;

  constructor(
    doc: Document,
    private readonly backdrop: FrameBackdrop,
    private readonly options: FramePanelOptions,
  ) {
    this.input = h(doc, 'input', {
      type: 'file',
      accept: FRAME_ACCEPT,
      hidden: true,
      'data-testid': 'frame-file',
    });
    this.input.addEventListener('change', () => void this.onPicked());
    this.title = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'frame-title' }, 'No frame');
    this.slider = h(doc, 'input', {
      type: 'range',
      min: T_MIN,
      max: T_MAX,
      step: 0.05,
      name: 'frame-time',
      'aria-label': 'Edit time T',
    });
    this.number = h(doc, 'input', {
      type: 'number',
      step: 'any',
      name: 'frame-time-value',
      'aria-label': 'Edit time T (value)',
    });
    this.slider.addEventListener('input', () => this.setTime(Number(this.slider.value)));
    this.number.addEventListener('change', () => this.setTime(Number(this.number.value)));
    this.beforeBox = h(doc, 'input', { type: 'checkbox', name: 'frame-before' });
    this.beforeBox.addEventListener('change', () => backdrop.setBefore(this.beforeBox.checked));
    this.diagnostics = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'frame-diagnostics' });
    this.note = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'frame-note', hidden: true });
    this.controls = h(
      doc,
      'div',
      { hidden: true },
      h(doc, 'div', { class: 'jf-row' }, h(doc, 'span', {}, 'T'), this.slider, this.number),
      labelled(doc, 'Before (as loaded) ', this.beforeBox),
      this.diagnostics,
      this.note,
      h(
        doc,
        'div',
        { class: 'jf-row' },
        button(doc, 'Remove frame', () => this.remove()),
      ),
    );
    this.element = h(
      doc,
      'section',
      { class: 'jf-frame-panel', 'data-testid': 'frame-panel', 'aria-label': 'Frame backdrop' },
      h(doc, 'h2', {}, 'Frame backdrop'),
      h(
        doc,
        'div',
        { class: 'jf-row' },
        button(doc, 'Load frame…', () => this.input.click(), {
          title: 'A simulation frame (NPZ, VTI, VDB with a density) deformed by the flow',
        }),
      ),
      this.input,
      this.title,
      this.controls,
    );
    backdrop.events.on('changed', (state) => this.show(state));
    this.show(backdrop.state);
  }

  /** The file of the loaded frame (for its export), or null. */
  get currentFile(): FrameFile | null {
    return this.backdrop.state.loaded ? this.file : null;
  }

  /** Load a frame file (the picker's, or a test's). */
  async load(name: string, bytes: Uint8Array): Promise<boolean> {
    const format = frameFormatOf(name);
    if (!format) {
      this.options.notify(`${name}: a frame is an .npz, .vti or .vdb file`, 'error');
      return false;
    }
    const file = { name, format, bytes };
    try {
      const frame = await readFrameFile(file, this.options.server ?? null);
      this.file = file;
      this.backdrop.load(frame, name);
      this.options.notify(`Frame ${name} loaded (${frame.resolution.join(' × ')}, ${frame.shown})`);
      return true;
    } catch (error) {
      this.options.notify((error as Error).message, 'error');
      return false;
    }
  }

  private async onPicked(): Promise<void> {
    const picked = this.input.files?.[0];
    this.input.value = '';
    if (!picked) return;
    await this.load(picked.name, new Uint8Array(await picked.arrayBuffer()));
  }

  private setTime(time: number): void {
    if (!Number.isFinite(time)) {
      this.options.notify(`T must be a number, got ${JSON.stringify(this.number.value)}`, 'error');
      this.number.value = String(this.backdrop.editTime);
      return;
    }
    this.backdrop.setTime(time);
  }

  private remove(): void {
    this.file = null;
    this.backdrop.clear();
  }

  private show(state: BackdropState): void {
    const root = this.element;
    root.dataset.loaded = String(state.loaded);
    root.dataset.quality = state.quality;
    root.dataset.builds = String(state.builds);
    root.dataset.time = String(state.time);
    root.dataset.before = String(state.before);
    root.dataset.centroid = state.centroid ? state.centroid.join(',') : '';
    root.dataset.massChange = String(state.massChange);
    root.dataset.maxDisplacement = String(state.maxDisplacement);
    this.controls.hidden = !state.loaded;
    if (!state.loaded) {
      this.title.textContent = 'No frame';
      return;
    }
    const grid = state.resolution.join(' × ');
    const preview = state.previewShape.join(' × ');
    this.title.textContent =
      `${state.name}: ${state.dim}D ${grid}, showing ${state.shown}` +
      (preview !== grid ? ` (preview ${preview})` : '');
    if (root.ownerDocument.activeElement !== this.number) this.number.value = String(state.time);
    this.slider.value = String(Math.min(T_MAX, Math.max(T_MIN, state.time)));
    this.beforeBox.checked = state.before;
    const percent = (100 * state.massChange).toFixed(2);
    this.diagnostics.textContent =
      `Mass change ${state.massChange >= 0 ? '+' : ''}${percent} %, largest displacement ` +
      `${state.maxDisplacement.toPrecision(3)} (${state.quality} preview, ` +
      `${Math.round(state.computeMs)} ms)`;
    this.note.textContent = state.note ?? '';
    this.note.hidden = state.note === null;
  }
}
