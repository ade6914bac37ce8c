/**
 * What the projection results show, as plain data: the comparison at equal bytes (the particles'
 * .jetz file, the grid resampled linearly and with cubic splines, zfp), the details table
 * (particles next to the linear resample), the verdict, the sigma sweep's chart series and the
 * colours of the slice images. No DOM here (projectDialog.ts draws it).
 */
import type {
  ComparisonRow,
  FieldPreview,
  ProjectionReport,
  ScalarImage,
  SweepRow,
} from '../../api/projectClient';

/** One row: what is measured, the particles' value and the baseline's ("—" when it has none). */
export interface ReportRow {
  readonly label: string;
  readonly particles: string;
  readonly baseline: string;
}

/** 3 significant digits, "—" for missing or non-finite values. */
export function num(value: number | null | undefined, digits = 3): string {
  if (typeof value !== 'number' || !Number.isFinite(value)) return '—';
  if (value !== 0 && (Math.abs(value) < 1e-3 || Math.abs(value) >= 10 ** digits))
    return value.toExponential(digits - 1);
  const text = value.toPrecision(digits);
  return text.includes('.') ? text.replace(/\.?0+$/, '') : text;
}

const bytes = (n: number) => `${Math.round(n).toLocaleString('en-US')} B`;
const DASH = '—';

/** The comparison at equal bytes: one column per way of storing the field, one row per measure. */
export interface ComparisonTable {
  readonly columns: readonly string[];
  readonly rows: readonly { readonly label: string; readonly values: readonly string[] }[];
}

const COLUMN_NAMES: Readonly<Record<string, string>> = {
  particles: 'Particles (.jetz)',
  'linear resample': 'Linear resample',
  'cubic resample': 'Cubic resample',
  zfp: 'zfp',
};

function setting(row: ComparisonRow, report: ProjectionReport): string {
  if (row.method === 'particles')
    return `${report.particles.toLocaleString('en-US')} particles, order ${report.order}`;
  if (row.resolution) return `${row.resolution.join(' × ')} grid`;
  if (typeof row.rate === 'number') return `${num(row.rate)} bits per value`;
  return DASH;
}

/** The comparison table of a report, or null when the report has none. */
export function comparisonTable(report: ProjectionReport): ComparisonTable | null {
  const entries = report.comparison;
  if (!entries || entries.length === 0) return null;
  const raw = report.bytes.raw ?? report.bytes.gridFloat32;
  const measure = (label: string, value: (row: ComparisonRow) => string) => ({
    label,
    values: entries.map(value),
  });
  return {
    columns: entries.map((row) => COLUMN_NAMES[row.method] ?? row.method),
    rows: [
      measure('Bytes', (row) => bytes(row.bytes)),
      measure('Ratio (raw float32 : bytes)', (row) => `${num(raw / row.bytes)} : 1`),
      measure('Relative L2 error', (row) => num(row.relative_l2)),
      measure('Max component error', (row) => num(row.max_abs)),
      measure('Error, 50th percentile', (row) => num(row.p50)),
      measure('Error, 90th percentile', (row) => num(row.p90)),
      measure('Error, 99th percentile', (row) => num(row.p99)),
      measure('mean |div u| (finite differences)', (row) => num(row.divergence_mean)),
      measure('max |div u| (finite differences)', (row) => num(row.divergence_max)),
      measure('Stored as', (row) => setting(row, report)),
    ],
  };
}

/**
 * The details table, in the order shown. The baseline is the grid resampled linearly into the
 * .jetz file's bytes (older reports: downsampled to the particles' float32 storage).
 */
export function reportRows(report: ProjectionReport): ReportRow[] {
  const b = report.baseline;
  const d = report.divergence;
  const baselineBytes = b.bytes ?? b.floats * 4;
  const stored = report.bytes.jetz ?? report.bytes.particleFloat32;
  const row = (label: string, particles: string, baseline: string = DASH): ReportRow => ({
    label,
    particles,
    baseline,
  });
  const percentiles = Object.keys(report.percentiles).sort((x, y) => Number(x) - Number(y));
  return [
    row('Relative L2 error', num(report.relativeL2), num(b.relativeL2)),
    row('RMS error', num(report.rms), num(b.rms)),
    row('Max error', num(report.max), num(b.max)),
    ...percentiles.map((p) =>
      row(`Error, ${p}th percentile`, num(report.percentiles[p]), num(b.percentiles[p])),
    ),
    row('max |div u| in (finite differences)', num(d.inputFdMax), num(d.inputFdMax)),
    row('mean |div u| in (finite differences)', num(d.inputFdMean), num(d.inputFdMean)),
    row('max |div u| out, analytic', num(d.outputAnalyticMax), DASH),
    row('max |div u| out (finite differences)', num(d.outputFdMax), num(b.divergenceFdMax)),
    row('mean |div u| out (finite differences)', num(d.outputFdMean), num(b.divergenceFdMean)),
    row(
      'Representation',
      `${report.particles.toLocaleString('en-US')} particles (order ${report.order})`,
      `${b.resolution.join(' × ')} grid`,
    ),
    row(
      report.bytes.jetz === undefined ? 'Storage (float32)' : 'Storage (.jetz file)',
      bytes(stored),
      bytes(baselineBytes),
    ),
    row('Scene JSON', bytes(report.bytes.sceneJson), DASH),
    row('Input grid (float32)', bytes(report.bytes.gridFloat32), bytes(report.bytes.gridFloat32)),
    row(
      'Compression ratio',
      `${num(report.compressionRatio)} : 1`,
      `${num(report.bytes.gridFloat32 / baselineBytes)} : 1`,
    ),
    row('Sigma', sigmaText(report), DASH),
    row('Spacing', num(report.spacing), DASH),
    row('Condition estimate', num(report.condition), DASH),
    row('Solver', report.method, 'linear upsampling'),
    ...(report.convergence ? [row('Solver stop', report.convergence.reason, DASH)] : []),
    ...storageRows(report).map(([label, value]) => row(label, value)),
    row('Time', `${num(report.seconds)} s`, DASH),
  ];
}

/**
 * The error the file's storage added, as (label, value): float16, or float32 mantissas a ratio
 * fit rounded to its budget; nothing for full float32.
 */
function storageRows(report: ProjectionReport): [string, string][] {
  const storage = report.storage;
  if (!storage) return [];
  const added = num(storage.addedRelativeL2);
  if (storage.precision !== 'float32') return [[`Error added by ${storage.precision}`, added]];
  const bits = storage.mantissaBits ?? 23;
  return bits < 23 ? [[`Error added by ${bits}-bit mantissas`, added]] : [];
}

function sigmaText(report: ProjectionReport): string {
  const [lo, hi] = report.sigmaRange ?? [report.sigma, report.sigma];
  return lo === hi ? num(report.sigma) : `${num(report.sigma)} (mean; ${num(lo)}…${num(hi)})`;
}

/** One sentence: who keeps the least error at this size (the server's verdict when it has one). */
export function verdict(report: ProjectionReport): string {
  if (typeof report.verdict === 'string' && report.verdict !== '') return report.verdict;
  const ours = report.relativeL2;
  const theirs = report.baseline.relativeL2;
  if (!(Number.isFinite(ours) && Number.isFinite(theirs)))
    return 'No comparison with the baseline.';
  const storage = `${num(report.compressionRatio)} : 1`;
  if (ours < theirs) {
    return (
      `The particles beat the downsampled grid at equal storage (${storage}): relative L2 ` +
      `${num(ours)} vs ${num(theirs)}, and they are divergence-free.`
    );
  }
  return (
    `The downsampled grid is more accurate at equal storage (${storage}): relative L2 ` +
    `${num(theirs)} vs ${num(ours)} for the particles (which are divergence-free).`
  );
}

/**
 * The sweep as chart series: x = sigma (ascending), errors and condition (null where missing or not
 * positive, for log scales).
 */
export interface SweepChartData {
  readonly sigma: number[];
  readonly holdout: (number | null)[];
  readonly train: (number | null)[];
  readonly condition: (number | null)[];
  /** Index of the sigma the sweep chose (smallest held-out error), or -1. */
  readonly chosen: number;
}

const positive = (v: number | null | undefined) =>
  typeof v === 'number' && Number.isFinite(v) && v > 0 ? v : null;

export function sweepChartData(sweep: readonly SweepRow[]): SweepChartData {
  const rows = [...sweep]
    .filter((r) => positive(r.sigma) !== null)
    .sort((a, b) => a.sigma - b.sigma);
  let chosen = -1;
  rows.forEach((r, i) => {
    if (
      Number.isFinite(r.holdoutError) &&
      (chosen < 0 || r.holdoutError < rows[chosen].holdoutError)
    )
      chosen = i;
  });
  return {
    sigma: rows.map((r) => r.sigma),
    holdout: rows.map((r) => positive(r.holdoutError)),
    train: rows.map((r) => positive(r.trainError)),
    condition: rows.map((r) => positive(r.condition)),
    chosen,
  };
}

/** The preview's numbers, in the order shown. */
export function previewRows(preview: FieldPreview): [string, string][] {
  const box = preview.boundsMin
    .map((lo, i) => `${'xyz'[i]} ${num(lo)}…${num(preview.boundsMax[i])}`)
    .join(', ');
  const d = preview.divergence;
  return [
    ['Grid', `${preview.resolution.join(' × ')} (${preview.dim}D, ${preview.format})`],
    ['Box', box],
    ['max |u|', num(preview.maxSpeed)],
    ['mean |u|', num(preview.meanSpeed)],
    ['max |div u| (finite differences)', num(d.fdMax)],
    ['mean |div u| (finite differences)', num(d.fdMean)],
    ['max |div u| · h / max |u|', num(d.relative)],
  ];
}

type Stop = readonly [number, number, number];
/** viridis, 9 stops (sequential: speed, error). */
const VIRIDIS: readonly Stop[] = [
  [68, 1, 84],
  [71, 44, 122],
  [59, 81, 139],
  [44, 113, 142],
  [33, 144, 141],
  [39, 173, 129],
  [92, 200, 99],
  [170, 220, 50],
  [253, 231, 37],
];
/** coolwarm, 5 stops (diverging: divergence, 0 in the middle). */
const COOLWARM: readonly Stop[] = [
  [59, 76, 192],
  [141, 176, 254],
  [221, 221, 221],
  [244, 154, 123],
  [180, 4, 38],
];

/** RGB of level 0..255 on the image's colour map (diverging for symmetric images). */
export function levelColor(level: number, symmetric: boolean): Stop {
  const stops = symmetric ? COOLWARM : VIRIDIS;
  const t = (Math.max(0, Math.min(255, level)) / 255) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(t));
  const f = t - i;
  const [a, b] = [stops[i], stops[i + 1]];
  return [
    Math.round(a[0] + f * (b[0] - a[0])),
    Math.round(a[1] + f * (b[1] - a[1])),
    Math.round(a[2] + f * (b[2] - a[2])),
  ];
}

/** CSS gradient of the colour map (for the colour bar). */
export function colorBarGradient(symmetric: boolean): string {
  const stops = [0, 64, 128, 191, 255].map((l) => `rgb(${levelColor(l, symmetric).join(' ')})`);
  return `linear-gradient(to right, ${stops.join(', ')})`;
}

/**
 * RGBA pixels of an image for a canvas of width × height: canvas row 0 is the top, i.e. the
 * highest v (the image's rows start at the low end of v).
 */
export function imagePixels(image: ScalarImage): Uint8ClampedArray<ArrayBuffer> {
  const { width, height } = image;
  const out = new Uint8ClampedArray(new ArrayBuffer(width * height * 4));
  for (let row = 0; row < height; row++) {
    const iv = height - 1 - row;
    for (let iu = 0; iu < width; iu++) {
      const [r, g, b] = levelColor(image.levels[iv * width + iu], image.symmetric);
      const k = (row * width + iu) * 4;
      out[k] = r;
      out[k + 1] = g;
      out[k + 2] = b;
      out[k + 3] = 255;
    }
  }
  return out;
}
