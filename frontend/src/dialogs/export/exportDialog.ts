/**
 * The Export dialog: target host (which picks the format and the axis preset, shown), resolution
 * per axis, scene or custom bounds, normalisation; the plan's warnings; a direct download for
 * small grids, a background job with progress, ETA and Cancel for big ones; then the report.
 */
import type { DialogContext } from '../context';
import { append, button, h, labelled, replaceChildren } from '../../view/dom';
import { dialogShell, openDialog } from '../shell';
import { downloadBlob, downloadUrl } from '../../view/download';
import {
  type ExportChoice,
  type ExportPlan,
  defaultResolution,
  describeAxes,
  FGA_MAX_SIZE,
  planExport,
  resampleTo,
  TARGETS,
  targetById,
} from './exportPlan';
import { renderReport } from './exportReportView';
import { DeformationsClient } from '../../api/deformationsClient';
import { DynamicsClient } from '../../api/dynamicsClient';
import { SequenceExportSection } from './sequenceExport';
import { type DialogSection, FrameExportSection } from '../frame/frameExport';
import type { ExportFormats, ExportsClient, Job, PresetId } from '../../api/exportsClient';
import { JobProgressView } from '../jobs/jobProgressView';
import type { Sleep } from '../jobs/jobWatcher';
import type { MessageLine } from '../messageLine';

type Client = Pick<ExportsClient, 'formats' | 'start' | 'job' | 'cancel' | 'resultUrl'>;

const AXES = ['x', 'y', 'z'];

export class ExportDialog {
  readonly dialog: HTMLDialogElement;
  private formats: ExportFormats | null = null;
  private readonly target: HTMLSelectElement;
  private readonly preset: HTMLSelectElement;
  private readonly axes: HTMLElement;
  private readonly unavailable: HTMLElement;
  private readonly gridFields: HTMLFieldSetElement;
  private readonly resolutionRow: HTMLElement;
  private readonly customBounds: HTMLInputElement;
  private readonly boundsRow: HTMLElement;
  private readonly normalize: HTMLInputElement;
  private readonly plan: HTMLUListElement;
  private readonly exportButton: HTMLButtonElement;
  private readonly progress: JobProgressView;
  private readonly report: HTMLElement;
  private resolution: HTMLInputElement[] = [];
  private boundsInputs: { min: HTMLInputElement[]; max: HTMLInputElement[] } = { min: [], max: [] };
  /** The loaded frame's deformed export, when the editor has a frame backdrop. */
  private readonly frameSection: DialogSection | null = null;
  /** A frame range of the moving field (keyframes or dynamics), as a job. */
  private readonly sequenceSection: DialogSection;
  /** Bounds the grid inputs were made for (rebuilt when the scene's box changes). */
  private gridKey: string | null = null;

  constructor(
    private readonly doc: Document,
    private readonly ctx: DialogContext,
    private readonly client: Client,
    private readonly messages: MessageLine,
    sleep?: Sleep,
  ) {
    const { dialog, body } = dialogShell(doc, 'Export field', 'export-dialog');
    this.dialog = dialog;
    this.target = h(doc, 'select', { name: 'target' });
    this.preset = h(doc, 'select', { name: 'preset' });
    this.axes = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'export-axes' });
    this.unavailable = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'export-unavailable' });
    this.resolutionRow = h(doc, 'div', { class: 'jf-row' });
    this.customBounds = h(doc, 'input', { type: 'checkbox', name: 'customBounds' });
    this.boundsRow = h(doc, 'div', { class: 'jf-bounds', hidden: true });
    this.normalize = h(doc, 'input', { type: 'checkbox', name: 'normalize' });
    this.gridFields = h(
      doc,
      'fieldset',
      { class: 'jf-grid' },
      h(doc, 'legend', {}, 'Grid'),
      h(doc, 'div', { class: 'jf-row' }, h(doc, 'span', {}, 'Resolution'), this.resolutionRow),
      labelled(doc, 'Custom bounds (instead of the scene’s)', this.customBounds),
      this.boundsRow,
      labelled(doc, 'Normalise (max |u| = 1)', this.normalize),
    );
    this.plan = h(doc, 'ul', { class: 'jf-plan', 'data-testid': 'export-messages' });
    this.exportButton = button(doc, 'Export', () => void this.run(), { class: 'jf-primary' });
    this.progress = new JobProgressView(doc, client, {
      noun: 'Export',
      testId: 'export-progress',
      onCancelError: (error) => this.messages.error('Cancel failed', error),
      sleep,
    });
    this.report = h(doc, 'div', { 'data-testid': 'export-report' });
    append(
      body,
      labelled(doc, 'Target', this.target),
      this.unavailable,
      labelled(doc, 'Axes', this.preset),
      this.axes,
      this.gridFields,
      this.plan,
      h(doc, 'div', { class: 'jf-actions' }, this.exportButton),
      this.progress.element,
      this.report,
    );
    const sequences = new DynamicsClient();
    const current = () => ctx.getScene();
    this.sequenceSection = new SequenceExportSection(doc, sequences, client, current, messages, {
      preset: () => this.preset.value,
      bounds: () => {
        const box = this.choice().bounds;
        return box && { min: [...box.min], max: [...box.max] };
      },
      blend: () => ctx.dynamicsBlend?.() ?? 0,
    });
    body.append(this.sequenceSection.element);
    if (ctx.frameExport) {
      const client = new DeformationsClient();
      const scene = () => ctx.getScene();
      const frame = ctx.frameExport;
      this.frameSection = new FrameExportSection(doc, frame, client, scene, messages, sleep);
      body.append(this.frameSection.element);
    }
    this.target.addEventListener('change', () => {
      this.preset.value = targetById(this.target.value).preset;
      // the report told of the previous target's file
      replaceChildren(this.report);
      this.update();
    });
    for (const control of [this.preset, this.normalize])
      control.addEventListener('change', () => this.update());
    this.customBounds.addEventListener('change', () => {
      this.boundsRow.hidden = !this.customBounds.checked;
      this.update();
    });
  }

  async open(): Promise<void> {
    openDialog(this.dialog);
    this.frameSection?.opened();
    this.sequenceSection.opened();
    const scene = this.ctx.getScene();
    if (this.gridKey !== JSON.stringify(scene.bounds)) this.buildGridInputs(scene);
    if (this.formats === null) {
      try {
        this.formats = await this.client.formats();
        this.fillChoices(this.formats);
      } catch (error) {
        this.messages.error('Cannot load the export formats', error);
        this.exportButton.disabled = true;
        return;
      }
    }
    this.update();
  }

  /** The dialog's current choice. */
  choice(): ExportChoice {
    const values = (inputs: HTMLInputElement[]) =>
      inputs.map((i) => (i.value.trim() === '' ? Number.NaN : Number(i.value)));
    return {
      target: targetById(this.target.value),
      preset: this.preset.value as PresetId,
      resolution: values(this.resolution),
      bounds: this.customBounds.checked
        ? { min: values(this.boundsInputs.min), max: values(this.boundsInputs.max) }
        : null,
      normalize: this.normalize.checked,
    };
  }

  private fillChoices(formats: ExportFormats): void {
    const doc = this.doc;
    const reasons: string[] = [];
    replaceChildren(
      this.target,
      ...TARGETS.map((t) => {
        const format = formats.formats.find((f) => f.id === t.format);
        const available = format?.available ?? false;
        if (!available)
          reasons.push(`${t.label}: ${format ? format.reason : 'not offered by this server'}`);
        return h(
          doc,
          'option',
          { value: t.id, disabled: !available },
          available ? t.label : `${t.label} (unavailable)`,
        );
      }),
    );
    this.unavailable.textContent =
      reasons.length > 0 ? `Unavailable here — ${[...new Set(reasons)].join('; ')}` : '';
    this.unavailable.hidden = reasons.length === 0;
    replaceChildren(
      this.preset,
      ...formats.presets.map((p) =>
        h(doc, 'option', { value: p.id }, p.id === 'identity' ? 'identity (our axes)' : p.id),
      ),
    );
    const first =
      TARGETS.find((t) => formats.formats.find((f) => f.id === t.format)?.available) ?? TARGETS[0];
    this.target.value = first.id;
    this.preset.value = first.preset;
  }

  private buildGridInputs(scene: ReturnType<DialogContext['getScene']>): void {
    const doc = this.doc;
    this.gridKey = JSON.stringify(scene.bounds);
    const defaults = defaultResolution(scene.bounds);
    this.resolution = defaults.map((n, i) => {
      const input = h(doc, 'input', {
        type: 'number',
        min: 1,
        step: 1,
        name: `resolution-${AXES[i]}`,
        'aria-label': `Resolution ${AXES[i]}`,
      });
      input.value = String(n);
      input.addEventListener('input', () => this.update());
      return input;
    });
    replaceChildren(
      this.resolutionRow,
      ...this.resolution.flatMap((input, i) => [i > 0 ? ' × ' : '', input]),
    );
    const corner = (which: 'min' | 'max') =>
      scene.bounds[which].map((v, i) => {
        const input = h(doc, 'input', {
          type: 'number',
          step: 'any',
          name: `bounds-${which}-${AXES[i]}`,
          'aria-label': `Bounds ${which} ${AXES[i]}`,
        });
        input.value = String(v);
        input.addEventListener('input', () => this.update());
        return input;
      });
    this.boundsInputs = { min: corner('min'), max: corner('max') };
    replaceChildren(
      this.boundsRow,
      h(doc, 'div', { class: 'jf-row' }, h(doc, 'span', {}, 'min'), ...this.boundsInputs.min),
      h(doc, 'div', { class: 'jf-row' }, h(doc, 'span', {}, 'max'), ...this.boundsInputs.max),
    );
  }

  /** Re-plan and show the warnings; returns the plan. */
  private update(): ExportPlan | null {
    if (this.formats === null) return null;
    const plan = planExport(this.choice(), this.ctx.getScene(), this.formats);
    const gridName =
      plan.format?.id === 'vdb' && plan.preset ? `; grid "${plan.preset.gridName}"` : '';
    this.axes.textContent = plan.preset ? `${describeAxes(plan.preset)}${gridName}` : '';
    this.gridFields.hidden = plan.format !== undefined && plan.format.kind !== 'grid';
    const doc = this.doc;
    replaceChildren(
      this.plan,
      ...plan.messages.map((m) =>
        h(
          doc,
          'li',
          { 'data-level': m.level, 'data-code': m.code },
          m.text,
          m.code === 'fga-size'
            ? button(doc, `Resample to ${FGA_MAX_SIZE}`, () => this.resample(), {
                class: 'jf-inline',
              })
            : null,
        ),
      ),
    );
    this.exportButton.disabled = plan.request === null || this.progress.busy;
    this.exportButton.textContent = plan.asJob ? 'Export (background job)' : 'Export';
    return plan;
  }

  private resample(): void {
    const next = resampleTo(this.choice().resolution, FGA_MAX_SIZE);
    this.resolution.forEach((input, i) => (input.value = String(next[i])));
    this.update();
  }

  private async run(): Promise<void> {
    const plan = this.update();
    if (plan?.request == null || this.progress.busy) return;
    replaceChildren(this.report);
    this.exportButton.disabled = true;
    try {
      const outcome = await this.client.start(plan.request);
      if (outcome.kind === 'file') {
        downloadBlob(this.doc, outcome.blob, outcome.filename);
        renderReport(this.doc, this.report, outcome.report, outcome.filename);
        this.messages.show(`Exported ${outcome.filename}`);
        return;
      }
      await this.follow(outcome.job);
    } catch (error) {
      this.messages.error('Export failed', error);
    } finally {
      this.update();
    }
  }

  private async follow(first: Job): Promise<void> {
    const final = await this.progress.follow(first);
    if (final.status === 'done') {
      const filename = final.filename ?? 'export';
      downloadUrl(this.doc, final.resultUrl ?? this.client.resultUrl(final.id), filename);
      renderReport(this.doc, this.report, final.report, filename);
      this.messages.show(`Exported ${filename}`);
    } else if (final.status === 'cancelled') {
      this.messages.show('Export cancelled');
    } else if (final.status === 'failed') {
      this.messages.show(`Export failed: ${final.error ?? 'unknown error'}`, 'error');
    }
  }

  /** Stop following a running job (the dialogs are being removed). */
  dispose(): void {
    this.progress.dispose();
    this.frameSection?.dispose();
    this.sequenceSection.dispose();
  }
}
