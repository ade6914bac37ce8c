/**
 * The Export dialog's "Deformed frame" part: the loaded frame (dialogs/frame/framePanel.ts)
 * moved by the scene's flow over the backdrop's T on the server (`POST /api/deformations`, a job
 * with its percentage and Cancel), downloaded in the input's format, with the server's
 * diagnostics: mass change per scalar, det Q (1 for a volume-keeping flow), largest displacement,
 * divergence before and after, the map's error.
 */
import type { DeformationReport, DeformationsClient } from '../../api/deformationsClient';
import type { Job } from '../../api/exportsClient';
import { ApiError } from '../../api/errors';
import type { JetfieldScene } from '../../model/generated/scene';
import { button, h, replaceChildren } from '../../view/dom';
import { downloadUrl } from '../../view/download';
import { JobProgressView } from '../jobs/jobProgressView';
import type { Sleep } from '../jobs/jobWatcher';
import type { MessageLine } from '../messageLine';
import type { FrameFile } from './frameFile';

export interface FrameExportSource {
  /** The loaded frame's file, or null. */
  readonly currentFile: FrameFile | null;
  /** The backdrop's edit time T. */
  readonly editTime: number;
}

/** A part the Export dialog shows under its own: its element, told when the dialog opens. */
export interface DialogSection {
  readonly element: HTMLElement;
  opened(): void;
  dispose(): void;
}

type Client = Pick<DeformationsClient, 'uploadFrame' | 'start' | 'job' | 'cancel' | 'resultUrl'>;

const fixed = (value: unknown, digits = 4) =>
  typeof value === 'number' && Number.isFinite(value) ? value.toPrecision(digits) : '—';

/** Rows (label, value) of the server's report, in the order shown. */
export function deformationRows(report: DeformationReport): [string, string][] {
  const rows: [string, string][] = [];
  for (const [name, mass] of Object.entries(report.mass ?? {})) {
    const percent = 100 * mass.relativeChange;
    rows.push([`Mass change (${name})`, `${percent >= 0 ? '+' : ''}${fixed(percent, 3)} %`]);
  }
  if (report.detQ) {
    const { min, max } = report.detQ;
    rows.push(['det Q (1: volume kept)', `${fixed(min, 6)} – ${fixed(max, 6)}`]);
  }
  if (report.maxDisplacement !== undefined)
    rows.push(['Largest displacement', fixed(report.maxDisplacement)]);
  if (report.divergence)
    rows.push([
      'max |div u| before → after (finite differences)',
      `${fixed(report.divergence.before.max, 3)} → ${fixed(report.divergence.after.max, 3)}`,
    ]);
  if (report.map)
    rows.push([
      'Flow map error (tolerance)',
      `${fixed(report.map.maxError, 2)} (${fixed(report.map.mapTolerance, 2)})`,
    ]);
  const method = report.method ? ` (${report.method})` : '';
  rows.push(['T, steps', `${report.time}, ${report.steps}${method}`]);
  if (report.interpolation) rows.push(['Interpolation', report.interpolation]);
  return rows;
}

export class FrameExportSection implements DialogSection {
  readonly element: HTMLElement;
  private readonly summary: HTMLElement;
  private readonly exportButton: HTMLButtonElement;
  private readonly progress: JobProgressView;
  private readonly report: HTMLElement;
  /** The upload of a file kept by the server (its id), reused while the same file is loaded. */
  private uploaded: { file: FrameFile; id: string } | null = null;

  constructor(
    private readonly doc: Document,
    private readonly source: FrameExportSource,
    private readonly client: Client,
    private readonly getScene: () => JetfieldScene,
    private readonly messages: MessageLine,
    sleep?: Sleep,
  ) {
    this.summary = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'frame-export-summary' });
    this.exportButton = button(doc, 'Export deformed frame', () => void this.run(), {
      class: 'jf-primary',
    });
    this.progress = new JobProgressView(doc, client, {
      noun: 'Deformation',
      testId: 'frame-export-progress',
      onCancelError: (error) => this.messages.error('Cancel failed', error),
      sleep,
    });
    this.report = h(doc, 'div', { 'data-testid': 'frame-export-report' });
    this.element = h(
      doc,
      'fieldset',
      { class: 'jf-grid', 'data-testid': 'frame-export' },
      h(doc, 'legend', {}, 'Deformed frame'),
      this.summary,
      h(doc, 'div', { class: 'jf-actions' }, this.exportButton),
      this.progress.element,
      this.report,
    );
  }

  /** The dialog opened: show what would be exported. */
  opened(): void {
    const file = this.source.currentFile;
    this.exportButton.disabled = file === null || this.progress.busy;
    this.summary.textContent = file
      ? `${file.name} moved by the scene's flow over T = ${this.source.editTime}, written as ` +
        `${file.format.toUpperCase()} with the same arrays and grid.`
      : 'Load a frame (Frame backdrop, under the panels) to export it deformed by the scene.';
  }

  dispose(): void {
    this.progress.dispose();
  }

  private async run(): Promise<void> {
    const file = this.source.currentFile;
    if (!file || this.progress.busy) return;
    this.exportButton.disabled = true;
    replaceChildren(this.report);
    try {
      const request = { scene: this.getScene(), time: this.source.editTime, format: file.format };
      let job: Job;
      try {
        job = await this.client.start({ ...request, field: await this.fieldId(file) });
      } catch (error) {
        // the server forgot the upload (expired): once more with a fresh one
        if (!(error instanceof ApiError && error.status === 404)) throw error;
        this.uploaded = null;
        job = await this.client.start({ ...request, field: await this.fieldId(file) });
      }
      await this.follow(job, file);
    } catch (error) {
      this.messages.error('Frame export failed', error);
    } finally {
      this.opened();
    }
  }

  private async fieldId(file: FrameFile): Promise<string> {
    if (this.uploaded?.file === file) return this.uploaded.id;
    const { id } = await this.client.uploadFrame(file.bytes, file.format, file.name);
    this.uploaded = { file, id };
    return id;
  }

  private async follow(first: Job, file: FrameFile): Promise<void> {
    const final = await this.progress.follow(first);
    if (final.status === 'done') {
      const stem = file.name.replace(/\.[^.]+$/, '');
      const filename = final.filename ?? `${stem}-deformed.${file.format}`;
      downloadUrl(this.doc, final.resultUrl ?? this.client.resultUrl(final.id), filename);
      this.showReport(final.report as DeformationReport | null);
      this.messages.show(`Exported ${filename}`);
    } else if (final.status === 'cancelled') {
      this.messages.show('Frame export cancelled');
    } else if (final.status === 'failed') {
      this.messages.show(`Frame export failed: ${final.error ?? 'unknown error'}`, 'error');
    }
  }

  private showReport(report: DeformationReport | null): void {
    const doc = this.doc;
    if (!report) {
      replaceChildren(this.report, h(doc, 'p', {}, 'Downloaded (no report sent).'));
      return;
    }
    const list = h(doc, 'dl', { class: 'jf-report' });
    for (const [label, value] of deformationRows(report))
      list.append(h(doc, 'dt', {}, label), h(doc, 'dd', {}, value));
    replaceChildren(this.report, list);
  }
}
