/**
 * The Export dialog's "Sequence" part: a frame range of the scene's moving field (its keyframes,
 * or the dynamics of its solved particles) sampled and written frame by frame on the server
 * (`POST /api/sequences`, a job with its percentage and Cancel), downloaded as one zip of
 * name_0001.ext ... or one NPZ with a time axis. The frames take the dialog's Axes and bounds
 * and, for dynamics, the Motion panel's blend (`SequencePlacement`).
 */
import type { DynamicsClient, SequenceRequest } from '../../api/dynamicsClient';
import type { Job } from '../../api/exportsClient';
import type { JetfieldScene } from '../../model/generated/scene';
import { timelineOf } from '../../model/keyframes';
import { button, h, labelled, replaceChildren } from '../../view/dom';
import { downloadUrl } from '../../view/download';
import type { DialogSection } from '../frame/frameExport';
import { type JobsApi, JobProgressView } from '../jobs/jobProgressView';
import type { Sleep } from '../jobs/jobWatcher';
import type { MessageLine } from '../messageLine';

type Client = Pick<DynamicsClient, 'startSequence'>;
type Jobs = JobsApi & { resultUrl(id: string): string };

/**
 * Where and how the frames are written, as the rest of the dialog says: its Axes preset, its
 * custom bounds (null: the scene's), and the Motion panel's blend b for dynamics. A sequence
 * for Unreal or Houdini must land in the same axes as a single frame exported for it.
 */
export interface SequencePlacement {
  preset(): string;
  bounds(): { min: number[]; max: number[] } | null;
  blend(): number;
}

const FORMATS = ['npz', 'vdb', 'vti', 'vf', 'fga'] as const;

function options(doc: Document, name: string, values: readonly [string, string][]) {
  const select = h(doc, 'select', { name, 'data-testid': name });
  for (const [value, label] of values) select.append(h(doc, 'option', { value }, label));
  return select;
}

const numberInput = (doc: Document, name: string, value: number, step = '1') =>
  h(doc, 'input', { type: 'number', name, value, step, min: '0', 'data-testid': name });

export class SequenceExportSection implements DialogSection {
  readonly element: HTMLElement;
  private readonly format: HTMLSelectElement;
  private readonly motion: HTMLSelectElement;
  private readonly packaging: HTMLSelectElement;
  private readonly cells: HTMLInputElement;
  private readonly first: HTMLInputElement;
  private readonly last: HTMLInputElement;
  private readonly fps: HTMLInputElement;
  private readonly summary: HTMLElement;
  private readonly startButton: HTMLButtonElement;
  private readonly progress: JobProgressView;
  private readonly report: HTMLElement;

  constructor(
    private readonly doc: Document,
    private readonly client: Client,
    private readonly jobs: Jobs,
    private readonly getScene: () => JetfieldScene,
    private readonly messages: MessageLine,
    private readonly placement: SequencePlacement,
    sleep?: Sleep,
  ) {
    this.format = options(doc, 'sequence-format', FORMATS.map((f) => [f, f]));
    this.motion = options(doc, 'sequence-motion', [
      ['timeline', 'Keyframes (the scene’s timeline)'],
      ['dynamics', 'Dynamics of the solved particles'],
    ]);
    this.packaging = options(doc, 'sequence-packaging', [
      ['zip', 'Zip of name_0001.ext …'],
      ['stack', 'One NPZ with a time axis'],
    ]);
    this.cells = numberInput(doc, 'sequence-cells', 32);
    this.first = numberInput(doc, 'sequence-first', 1);
    this.last = numberInput(doc, 'sequence-last', 24);
    this.fps = numberInput(doc, 'sequence-fps', 24, 'any');
    this.summary = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'sequence-summary' });
    this.startButton = button(doc, 'Export sequence (background job)', () => void this.run(), {
      class: 'jf-primary',
      'data-testid': 'sequence-start',
    });
    this.progress = new JobProgressView(doc, jobs, {
      noun: 'Sequence',
      testId: 'sequence-progress',
      onCancelError: (error) => this.messages.error('Cancel failed', error),
      sleep,
    });
    this.report = h(doc, 'div', { 'data-testid': 'sequence-report' });
    this.element = h(
      doc,
      'fieldset',
      { class: 'jf-grid', 'data-testid': 'sequence-export' },
      h(doc, 'legend', {}, 'Sequence'),
      this.summary,
      h(doc, 'div', { class: 'jf-row' }, labelled(doc, 'Motion ', this.motion)),
      h(doc, 'div', { class: 'jf-row' }, labelled(doc, 'Format ', this.format),
        labelled(doc, 'Cells per axis ', this.cells)),  // prettier-ignore
      h(doc, 'div', { class: 'jf-row' }, labelled(doc, 'Frames ', this.first),
        labelled(doc, 'to ', this.last), labelled(doc, 'fps ', this.fps)),  // prettier-ignore
      h(doc, 'div', { class: 'jf-row' }, labelled(doc, 'Files ', this.packaging)),
      h(doc, 'div', { class: 'jf-actions' }, this.startButton),
      this.progress.element,
      this.report,
    );
  }

  /** The dialog opened: say what the motion is. */
  opened(): void {
    const timeline = timelineOf(this.getScene());
    const motion = timeline
      ? `The scene has ${timeline.keys.length} keys` + (timeline.loop ? ' (looping).' : '.')
      : 'The scene has no keys: its field is still unless the dynamics move it.';
    this.summary.textContent = `${motion} Frames take the Axes and bounds above.`;
    this.startButton.disabled = this.progress.busy;
  }

  dispose(): void {
    this.progress.dispose();
  }

  /** The request of the fields as they are. */
  request(): SequenceRequest {
    const scene = this.getScene();
    const n = Math.max(1, Math.round(Number(this.cells.value)));
    const motion = this.motion.value as 'timeline' | 'dynamics';
    const bounds = this.placement.bounds();
    return {
      scene,
      format: this.format.value as SequenceRequest['format'],
      resolution: new Array<number>(scene.dim).fill(n),
      preset: this.placement.preset(),
      ...(bounds ? { bounds } : {}),
      first: Math.round(Number(this.first.value)),
      last: Math.round(Number(this.last.value)),
      fps: Number(this.fps.value),
      motion,
      ...(motion === 'dynamics' ? { blend: this.placement.blend() } : {}),
      packaging: this.packaging.value as 'zip' | 'stack',
    };
  }

  private async run(): Promise<void> {
    if (this.progress.busy) return;
    this.startButton.disabled = true;
    replaceChildren(this.report);
    try {
      const job = await this.client.startSequence(this.request());
      await this.follow(job);
    } catch (error) {
      this.messages.error('Sequence export failed', error);
    } finally {
      this.startButton.disabled = false;
    }
  }

  private async follow(first: Job): Promise<void> {
    const final = await this.progress.follow(first);
    if (final.status === 'done') {
      const filename = final.filename ?? 'sequence.zip';
      downloadUrl(this.doc, final.resultUrl ?? this.jobs.resultUrl(final.id), filename);
      const frames = (final.report?.frames as number | undefined) ?? 0;
      this.report.textContent = `${frames} frames in ${filename}`;
      this.messages.show(`Exported ${filename}`);
    } else if (final.status === 'cancelled') {
      this.messages.show('Sequence export cancelled');
    } else if (final.status === 'failed') {
      this.messages.show(`Sequence export failed: ${final.error ?? 'unknown error'}`, 'error');
    }
  }
}
