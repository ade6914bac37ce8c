/**
 * "Project a field": import a velocity field file (NPZ, VTI, VDB, FGA, VF) and preview it (grid,
 * speeds, finite-difference divergence, a slice with streamlines), choose the fit (layout, size,
 * sigma, order, ridge, or a ratio R : 1 of the .jetz file's real bytes), run it as a background
 * job with progress and Cancel, read the comparison at equal bytes (linear and cubic resampling,
 * zfp) with its verdict, the sigma sweep and the error on any slice, download the .jetz file, and
 * open the fitted particles in the editor (one undoable scene load).
 */
import './project.css';
import { append, button, h, labelled, replaceChildren } from '../../view/dom';
import { downloadBlob } from '../../view/download';
import { closeDialog, dialogShell, openDialog } from '../shell';
import type { Job } from '../../api/exportsClient';
import { JobProgressView } from '../jobs/jobProgressView';
import type { Sleep } from '../jobs/jobWatcher';
import type { MessageLine } from '../messageLine';
import {
  type AxisName,
  type FieldFormat,
  type FieldPreview,
  type FieldSlice,
  formatOfFile,
  jetzBytes,
  type ProjectClient,
  type ProjectionReport,
  projectionReport,
} from '../../api/projectClient';
import {
  DEFAULT_FORM,
  describeDefaults,
  type Layout,
  type Precision,
  type ProjectionForm,
  projectionQuery,
  serverChoosesOrder,
  type RatioMode,
  type SpacingUnit,
  voxelSize,
} from './projectOptions';
import {
  comparisonTable,
  previewRows,
  reportRows,
  sweepChartData,
  verdict,
} from './projectReport';
import type { SceneLoader } from '../sceneLoader';
import { withSteadyEta } from './etaSmoother';
import { definitionList, SliceView } from './projectSliceView';
import { drawSweepChart } from './projectSweepChart';
import { ErrorSliceView } from './projectErrorSlice';

type Client = Pick<ProjectClient, 'importField' | 'slice' | 'start' | 'job' | 'cancel' | 'scene'>;

const FORMATS: readonly [FieldFormat, string][] = [
  ['npz', 'NPZ (NumPy)'],
  ['vti', 'VTI (VTK, ParaView)'],
  ['vdb', 'VDB (OpenVDB: Houdini, Blender)'],
  ['fga', 'FGA (Unreal)'],
  ['vf', 'VF (Unity VFX Graph)'],
];

function select<T extends string>(
  doc: Document,
  name: string,
  options: readonly (readonly [T, string])[],
  value: T,
): HTMLSelectElement {
  const element = h(
    doc,
    'select',
    { name },
    ...options.map(([v, label]) => h(doc, 'option', { value: v }, label)),
  );
  element.value = value;
  return element;
}

function numberInput(
  doc: Document,
  name: string,
  label: string,
  value: string,
  placeholder = '',
): HTMLInputElement {
  const input = h(doc, 'input', {
    type: 'text',
    inputmode: 'decimal',
    name,
    'aria-label': label,
    placeholder,
    class: 'jf-number',
  });
  input.value = value;
  return input;
}

/** The file's real bytes and ratios, in one line. */
function storageText(report: ProjectionReport): string {
  const file = report.bytes.jetz;
  if (file === undefined) return '';
  const raw = report.bytes.raw ?? report.bytes.gridFloat32;
  const precision = report.storage?.precision ?? 'float32';
  const target = report.ratio ? ` (asked ${report.ratio.target} : 1)` : '';
  return (
    `.jetz file: ${file.toLocaleString('en-US')} bytes (${precision}), ` +
    `${(raw / file).toPrecision(3)} : 1 against the ${raw.toLocaleString('en-US')} bytes of ` +
    `raw float32 samples${target}.`
  );
}

export class ProjectDialog {
  readonly dialog: HTMLDialogElement;
  private readonly fileInput: HTMLInputElement;
  private readonly format: HTMLSelectElement;
  private readonly importButton: HTMLButtonElement;
  private readonly error: HTMLElement;
  private readonly previewBox: HTMLElement;
  /** Slice axis, index and quantity: 3D fields only (a 2D field is its one slice). */
  private readonly sliceControls: HTMLElement;
  private readonly previewStats: HTMLElement;
  private readonly warnings: HTMLUListElement;
  private readonly axis: HTMLSelectElement;
  private readonly index: HTMLInputElement;
  private readonly quantity: HTMLSelectElement;
  private readonly previewSlice: SliceView;
  private readonly form: {
    layout: HTMLSelectElement;
    particles: HTMLInputElement;
    spacing: HTMLInputElement;
    spacingUnit: HTMLSelectElement;
    sigmaMode: HTMLSelectElement;
    sigma: HTMLInputElement;
    order: HTMLSelectElement;
    ridge: HTMLInputElement;
    ratioMode: HTMLSelectElement;
    ratio: HTMLInputElement;
    precision: HTMLSelectElement;
  };
  private readonly optionsBox: HTMLFieldSetElement;
  private readonly summary: HTMLElement;
  private readonly formError: HTMLElement;
  private readonly runButton: HTMLButtonElement;
  private readonly progress: JobProgressView;
  private readonly results: HTMLElement;
  private readonly verdictLine: HTMLElement;
  private readonly table: HTMLTableElement;
  private readonly comparison: HTMLTableElement;
  private readonly storageLine: HTMLElement;
  private readonly downloadButton: HTMLButtonElement;
  private readonly chart: HTMLElement;
  private readonly errorSlice: ErrorSliceView;
  private readonly openButton: HTMLButtonElement;
  private file: File | null = null;
  private preview: FieldPreview | null = null;
  private slice: FieldSlice | null = null;
  private finished: { job: Job; name: string } | null = null;
  private chartInstance: { destroy(): void } | null = null;

  constructor(
    private readonly doc: Document,
    private readonly client: Client,
    private readonly loader: SceneLoader,
    private readonly messages: MessageLine,
    sleep?: Sleep,
  ) {
    const { dialog, body } = dialogShell(doc, 'Project a field', 'project-dialog');
    this.dialog = dialog;
    this.dialog.classList.add('jf-project');
    this.fileInput = h(doc, 'input', {
      type: 'file',
      accept: '.npz,.vti,.vdb,.fga,.vf',
      name: 'field-file',
      'data-testid': 'project-file',
      'aria-label': 'Field file',
    });
    this.format = select(doc, 'format', FORMATS, 'npz');
    this.importButton = button(doc, 'Import', () => void this.importFile(), { disabled: true });
    this.error = h(doc, 'p', {
      class: 'jf-error',
      role: 'alert',
      'data-testid': 'project-error',
      hidden: true,
    });

    this.warnings = h(doc, 'ul', { class: 'jf-plan', 'data-testid': 'project-warnings' });
    this.previewStats = h(doc, 'div', { 'data-testid': 'project-preview-stats' });
    this.axis = select<AxisName>(
      doc,
      'axis',
      [
        ['x', 'x'],
        ['y', 'y'],
        ['z', 'z'],
      ],
      'z',
    );
    this.index = h(doc, 'input', {
      type: 'number',
      min: 0,
      step: 1,
      name: 'index',
      'aria-label': 'Slice index',
    });
    this.quantity = select(
      doc,
      'quantity',
      [
        ['speed', '|u| (speed)'],
        ['divergence', 'div u (finite differences)'],
      ],
      'speed',
    );
    this.previewSlice = new SliceView(doc, 'project-preview-slice');
    const sliceControls = h(
      doc,
      'div',
      { class: 'jf-row jf-slice-controls' },
      labelled(doc, 'Slice axis', this.axis),
      labelled(doc, 'Index', this.index),
    );
    this.sliceControls = sliceControls;
    this.previewBox = h(
      doc,
      'section',
      { 'data-testid': 'project-preview', hidden: true },
      h(doc, 'h3', {}, 'Preview'),
      this.warnings,
      h(
        doc,
        'div',
        { class: 'jf-project-preview' },
        this.previewStats,
        h(
          doc,
          'div',
          {},
          h(doc, 'div', { class: 'jf-row' }, sliceControls, labelled(doc, 'Show', this.quantity)),
          this.previewSlice.element,
        ),
      ),
    );

    this.form = {
      layout: select<Layout>(
        doc,
        'layout',
        [
          ['grid', 'grid (regular)'],
          ['poisson', 'Poisson disk'],
          ['adaptive', 'adaptive (more where the fit is worst)'],
        ],
        DEFAULT_FORM.layout,
      ),
      particles: numberInput(doc, 'particles', 'Particles', DEFAULT_FORM.particles, 'default'),
      spacing: numberInput(doc, 'spacing', 'Spacing', DEFAULT_FORM.spacing, 'default'),
      spacingUnit: select<SpacingUnit>(
        doc,
        'spacingUnit',
        [
          ['voxels', 'voxels'],
          ['world', 'world units'],
        ],
        DEFAULT_FORM.spacingUnit,
      ),
      sigmaMode: select(
        doc,
        'sigmaMode',
        [
          ['auto', 'auto (sweep, held-out error)'],
          ['manual', 'manual'],
        ],
        DEFAULT_FORM.sigmaMode,
      ),
      sigma: numberInput(doc, 'sigma', 'Sigma value', DEFAULT_FORM.sigma, 'world units'),
      order: select(
        doc,
        'order',
        [
          ['0', '0 (momentum)'],
          ['1', '1 (momentum and mu)'],
        ],
        String(DEFAULT_FORM.order),
      ),
      ridge: numberInput(doc, 'ridge', 'Ridge', DEFAULT_FORM.ridge),
      ratioMode: select<RatioMode>(
        doc,
        'ratioMode',
        [
          ['off', 'off (particles or spacing)'],
          ['10', '10 : 1'],
          ['30', '30 : 1'],
          ['custom', 'custom'],
        ],
        DEFAULT_FORM.ratioMode,
      ),
      ratio: numberInput(doc, 'ratio', 'Custom ratio', DEFAULT_FORM.ratio, 'R in R : 1'),
      precision: select<Precision>(
        doc,
        'precision',
        [
          ['float32', 'float32'],
          ['float16', 'float16 (half the bytes)'],
        ],
        DEFAULT_FORM.precision,
      ),
    };
    const f = this.form;
    this.summary = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'project-summary' });
    this.formError = h(doc, 'p', {
      class: 'jf-error',
      role: 'alert',
      'data-testid': 'project-form-error',
      hidden: true,
    });
    this.runButton = button(doc, 'Project', () => void this.run(), { class: 'jf-primary' });
    this.optionsBox = h(
      doc,
      'fieldset',
      { class: 'jf-grid', hidden: true },
      h(doc, 'legend', {}, 'Fit'),
      h(
        doc,
        'div',
        { class: 'jf-row' },
        labelled(doc, 'Ratio', f.ratioMode),
        f.ratio,
        labelled(doc, 'Precision', f.precision),
      ),
      labelled(doc, 'Layout', f.layout),
      h(
        doc,
        'div',
        { class: 'jf-row' },
        labelled(doc, 'Particles', f.particles),
        labelled(doc, 'Spacing', f.spacing),
        f.spacingUnit,
      ),
      h(doc, 'div', { class: 'jf-row' }, labelled(doc, 'Sigma', f.sigmaMode), f.sigma),
      h(
        doc,
        'div',
        { class: 'jf-row' },
        labelled(doc, 'Order', f.order),
        labelled(doc, 'Ridge', f.ridge),
      ),
      h(
        doc,
        'p',
        { class: 'jf-hint' },
        'A ratio sizes the .jetz file against the raw float32 samples (grid layout). Otherwise ' +
          'Spacing wins over Particles for the grid and Poisson layouts; the adaptive layout ' +
          'adds particles up to Particles.',
      ),
      this.summary,
      this.formError,
      h(doc, 'div', { class: 'jf-actions' }, this.runButton),
    );
    // right below the Project button, where the user looks after pressing it
    this.progress = new JobProgressView(doc, withSteadyEta(client), {
      noun: 'Projection',
      testId: 'project-progress',
      onCancelError: (error) => this.showError(`Cancel failed: ${this.describe(error)}`),
      sleep,
    });
    this.optionsBox.append(this.progress.element);

    this.verdictLine = h(doc, 'p', { 'data-testid': 'project-verdict' });
    this.table = h(doc, 'table', { class: 'jf-table', 'data-testid': 'project-report' });
    this.comparison = h(doc, 'table', {
      class: 'jf-table',
      'data-testid': 'project-comparison',
    });
    this.storageLine = h(doc, 'p', { class: 'jf-hint', 'data-testid': 'project-storage' });
    this.downloadButton = button(doc, 'Download .jetz', () => this.downloadJetz(), {
      'data-testid': 'project-download',
    });
    this.chart = h(doc, 'div', { class: 'jf-chart', 'data-testid': 'project-sweep' });
    this.errorSlice = new ErrorSliceView(doc);
    this.openButton = button(doc, 'Open in editor', () => void this.openResult(), {
      class: 'jf-primary',
    });
    this.results = h(
      doc,
      'section',
      { 'data-testid': 'project-results', hidden: true },
      h(doc, 'h3', {}, 'Result'),
      this.verdictLine,
      this.storageLine,
      h(doc, 'div', { class: 'jf-actions' }, this.openButton, this.downloadButton),
      h(doc, 'h3', {}, 'At equal bytes'),
      this.comparison,
      h(doc, 'h3', {}, 'Details'),
      this.table,
      h(doc, 'h3', {}, 'Sigma sweep'),
      this.chart,
      h(doc, 'h3', {}, 'Error |u_fit − u|'),
      this.errorSlice.element,
    );

    append(
      body,
      h(
        doc,
        'p',
        { class: 'jf-hint' },
        'Fit free jet particles to a velocity field from a simulation: a compact, exactly ' +
          'divergence-free field you can edit and re-export.',
      ),
      h(
        doc,
        'div',
        { class: 'jf-row' },
        labelled(doc, 'Field file', this.fileInput),
        labelled(doc, 'Format', this.format),
        this.importButton,
      ),
      this.error,
      this.previewBox,
      this.optionsBox,
      this.results,
    );

    this.fileInput.addEventListener('change', () => {
      this.file = this.fileInput.files?.[0] ?? null;
      this.importButton.disabled = this.file === null;
      if (this.file === null) return;
      const detected = formatOfFile(this.file.name);
      if (detected) {
        this.format.value = detected;
        void this.importFile();
      } else {
        this.showError(`${this.file.name}: unknown extension; choose its format, then Import`);
      }
    });
    this.axis.addEventListener('change', () => void this.loadSlice(this.axis.value as AxisName));
    this.index.addEventListener(
      'change',
      () => void this.loadSlice(this.axis.value as AxisName, Number(this.index.value)),
    );
    this.quantity.addEventListener('change', () => this.drawPreview());
    for (const control of Object.values(f))
      control.addEventListener('input', () => this.updateForm());
    for (const control of Object.values(f))
      control.addEventListener('change', () => this.updateForm());
  }

  open(): void {
    openDialog(this.dialog);
  }

  /** The form's values. */
  formValues(): ProjectionForm {
    const f = this.form;
    return {
      layout: f.layout.value as Layout,
      particles: f.particles.value,
      spacing: f.spacing.value,
      spacingUnit: f.spacingUnit.value as SpacingUnit,
      sigmaMode: f.sigmaMode.value as 'auto' | 'manual',
      sigma: f.sigma.value,
      order: f.order.value === '1' ? 1 : 0,
      ridge: f.ridge.value,
      ratioMode: f.ratioMode.value as RatioMode,
      ratio: f.ratio.value,
      precision: f.precision.value as Precision,
    };
  }

  private showError(message: string | null): void {
    this.error.hidden = message === null;
    this.error.textContent = message ?? '';
  }

  private describe(error: unknown): string {
    return typeof (error as { describe?: unknown })?.describe === 'function'
      ? (error as { describe(): string }).describe()
      : ((error as Error)?.message ?? String(error));
  }

  private async importFile(): Promise<void> {
    const file = this.file;
    if (file === null) return;
    this.showError(null);
    this.importButton.disabled = true;
    this.importButton.textContent = 'Importing…';
    try {
      const preview = await this.client.importField(
        file,
        this.format.value as FieldFormat,
        file.name,
      );
      this.preview = preview;
      this.slice = preview.slice;
      this.finished = null;
      this.results.hidden = true;
      this.progress.hide();
      this.showPreview(preview);
      this.messages.show(`Imported ${file.name}: ${preview.resolution.join(' × ')} grid`);
    } catch (error) {
      this.showError(`${file.name} was not imported: ${this.describe(error)}`);
    } finally {
      this.importButton.disabled = false;
      this.importButton.textContent = 'Import';
    }
  }

  private showPreview(preview: FieldPreview): void {
    const doc = this.doc;
    replaceChildren(
      this.previewStats,
      definitionList(doc, previewRows(preview), 'project-preview-table'),
    );
    replaceChildren(
      this.warnings,
      ...preview.warnings.map((w) => h(doc, 'li', { 'data-level': 'warning' }, w)),
    );
    const is3d = preview.dim === 3;
    this.axis.disabled = !is3d;
    this.index.disabled = !is3d;
    this.sliceControls.hidden = !is3d;
    this.axis.value = preview.slice.axis;
    this.index.max = String(preview.slice.count - 1);
    this.index.value = String(preview.slice.index);
    this.previewBox.hidden = false;
    this.optionsBox.hidden = false;
    this.drawPreview();
    this.updateForm();
  }

  private async loadSlice(axis: AxisName, index?: number): Promise<void> {
    const preview = this.preview;
    if (preview === null || preview.dim !== 3) return;
    try {
      this.slice = await this.client.slice(preview.id, axis, index);
      this.index.max = String(this.slice.count - 1);
      this.index.value = String(this.slice.index);
      this.showError(null);
      this.drawPreview();
    } catch (error) {
      this.showError(`Cannot show that slice: ${this.describe(error)}`);
    }
  }

  private drawPreview(): void {
    const s = this.slice;
    if (s === null) return;
    const divergence = this.quantity.value === 'divergence';
    const where =
      this.preview?.dim === 3
        ? `slice ${s.axis} = ${s.coordinate.toPrecision(3)} (index ${s.index} of ${s.count})`
        : 'the whole 2D field';
    const lines = this.preview?.dim === 3 ? 'streamlines of the in-plane velocity' : 'streamlines';
    this.previewSlice.draw(
      {
        image: divergence ? s.divergence : s.speed,
        uRange: s.uRange,
        vRange: s.vRange,
        lines: s.streamlines,
        axes: [s.uAxis, s.vAxis],
        quantity: divergence ? 'div u' : '|u|',
      },
      `${divergence ? 'div u (finite differences)' : 'Speed |u|'} on ${where}, ${s.uAxis} → ` +
        `right, ${s.vAxis} → up; ${s.streamlines.length} ${lines}.`,
    );
  }

  private updateForm(): void {
    const values = this.formValues();
    this.form.sigma.disabled = values.sigmaMode !== 'manual';
    this.form.ratio.disabled = values.ratioMode !== 'custom';
    const byRatio = values.ratioMode !== 'off';
    this.form.particles.disabled = byRatio;
    this.form.spacing.disabled = byRatio;
    this.form.order.disabled = serverChoosesOrder(values);
    this.form.precision.disabled = !byRatio;
    const preview = this.preview;
    if (preview === null) return;
    const checked = projectionQuery(values, voxelSize(preview.spacing));
    this.summary.textContent = describeDefaults(values, preview.resolution);
    this.runButton.disabled = !checked.ok || this.progress.busy;
    this.formError.hidden = checked.ok;
    this.formError.textContent = checked.ok ? '' : checked.message;
    for (const [name, control] of Object.entries(this.form))
      control.toggleAttribute('aria-invalid', !checked.ok && checked.field === name);
  }

  private async run(): Promise<void> {
    const preview = this.preview;
    if (preview === null || this.progress.busy) return;
    const checked = projectionQuery(this.formValues(), voxelSize(preview.spacing));
    if (!checked.ok) {
      this.updateForm();
      return;
    }
    this.showError(null);
    // a previous result stays (dimmed) until this run replaces it; a cancelled run keeps it
    this.results.dataset.stale = 'true';
    this.runButton.disabled = true;
    try {
      const job = await this.client.start(preview.id, checked.query);
      await this.follow(job, preview.name || 'the field');
    } catch (error) {
      this.showError(`Projection failed: ${this.describe(error)}`);
    } finally {
      delete this.results.dataset.stale;
      this.updateForm();
    }
  }

  private async follow(first: Job, name: string): Promise<void> {
    this.progress.element.scrollIntoView?.({ block: 'nearest' });
    const final = await this.progress.follow(first);
    if (final.status === 'done') {
      this.finished = { job: final, name };
      await this.showResults(projectionReport(final.report));
      this.messages.show(`Projected ${name}: ${final.report?.particles ?? '?'} particles`);
    } else if (final.status === 'cancelled') {
      this.messages.show('Projection cancelled');
    } else if (final.status === 'failed') {
      this.showError(`Projection failed: ${final.error ?? 'unknown error'}`);
    }
  }

  private async showResults(report: ProjectionReport): Promise<void> {
    const doc = this.doc;
    this.results.hidden = false;
    this.verdictLine.textContent = verdict(report);
    this.storageLine.textContent = storageText(report);
    this.downloadButton.disabled = report.jetz === undefined;
    this.drawComparison(report);
    const head = h(
      doc,
      'thead',
      {},
      h(
        doc,
        'tr',
        {},
        h(doc, 'th', {}, 'Measure'),
        h(doc, 'th', {}, 'Particles'),
        h(doc, 'th', {}, 'Downsampled grid (equal storage)'),
      ),
    );
    const rows = reportRows(report).map((r) =>
      h(
        doc,
        'tr',
        {},
        h(doc, 'th', { scope: 'row' }, r.label),
        h(doc, 'td', {}, r.particles),
        h(doc, 'td', {}, r.baseline),
      ),
    );
    replaceChildren(this.table, head, h(doc, 'tbody', {}, ...rows));
    this.errorSlice.show(report);
    await this.drawChart(report);
  }

  private drawComparison(report: ProjectionReport): void {
    const doc = this.doc;
    const table = comparisonTable(report);
    this.comparison.hidden = table === null;
    if (table === null) {
      replaceChildren(this.comparison);
      return;
    }
    const head = h(
      doc,
      'thead',
      {},
      h(
        doc,
        'tr',
        {},
        h(doc, 'th', {}, 'Measure'),
        ...table.columns.map((c) => h(doc, 'th', { scope: 'col' }, c)),
      ),
    );
    const rows = table.rows.map((r) =>
      h(
        doc,
        'tr',
        {},
        h(doc, 'th', { scope: 'row' }, r.label),
        ...r.values.map((v) => h(doc, 'td', {}, v)),
      ),
    );
    replaceChildren(this.comparison, head, h(doc, 'tbody', {}, ...rows));
  }

  private downloadJetz(): void {
    const finished = this.finished;
    const report = finished ? projectionReport(finished.job.report) : null;
    const data = report ? jetzBytes(report) : null;
    if (report === null || data === null || !report.jetz) return;
    const stem = (finished?.name ?? 'projection').replace(/\.[^.]+$/, '') || 'projection';
    downloadBlob(this.doc, new Blob([data], { type: report.jetz.mediaType }), `${stem}.jetz`);
    this.messages.show(`Downloaded ${stem}.jetz (${data.length.toLocaleString('en-US')} bytes)`);
  }

  private async drawChart(report: ProjectionReport): Promise<void> {
    this.chartInstance?.destroy();
    this.chartInstance = null;
    const data = sweepChartData(report.sweep);
    Object.assign(this.chart.dataset, {
      points: String(data.sigma.length),
      chosen: data.chosen >= 0 ? String(data.sigma[data.chosen]) : '',
    });
    if (data.sigma.length === 0) {
      replaceChildren(
        this.chart,
        h(
          this.doc,
          'p',
          { class: 'jf-hint' },
          'Sigma was given, so no sweep ran; choose Sigma: auto to see the error and condition ' +
            'against sigma.',
        ),
      );
      return;
    }
    try {
      this.chartInstance = await drawSweepChart(
        this.chart,
        data,
        Math.max(320, Math.min(720, this.chart.clientWidth || 640)),
      );
    } catch (error) {
      replaceChildren(
        this.chart,
        h(
          this.doc,
          'p',
          { class: 'jf-error' },
          `Cannot draw the chart: ${(error as Error).message}`,
        ),
      );
    }
  }

  private async openResult(): Promise<void> {
    const finished = this.finished;
    if (finished === null) return;
    this.openButton.disabled = true;
    try {
      const scene = await this.client.scene(finished.job);
      if (
        this.loader.openScene(
          scene,
          `Open projection of ${finished.name}`,
          `the projection of ${finished.name}`,
        )
      )
        closeDialog(this.dialog);
    } catch (error) {
      this.showError(`Cannot open the result: ${this.describe(error)}`);
    } finally {
      this.openButton.disabled = false;
    }
  }

  /** Stop following a running job (the dialogs are being removed). */
  dispose(): void {
    this.progress.dispose();
    this.chartInstance?.destroy();
  }
}
