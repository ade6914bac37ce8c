import { describe, expect, it } from 'vitest';
import type {
  FieldPreview,
  ProjectionReport,
  ScalarImage,
  SweepRow,
} from '../../../src/api/projectClient';
import {
  comparisonTable,
  imagePixels,
  levelColor,
  num,
  previewRows,
  reportRows,
  sweepChartData,
  verdict,
} from '../../../src/dialogs/project/projectReport';
import { chartColumns, chartOptions } from '../../../src/dialogs/project/projectSweepChart';

const image = (
  width: number,
  height: number,
  levels: number[],
  symmetric = false,
): ScalarImage => ({ width, height, min: 0, max: 1, symmetric, levels });

function report(over: Partial<ProjectionReport> = {}): ProjectionReport {
  return {
    layout: 'grid',
    order: 0,
    particles: 49,
    sigma: 0.429,
    sigmaRange: [0.429, 0.429],
    spacing: 0.286,
    relativeL2: 0.0699,
    rms: 0.152,
    max: 0.301,
    percentiles: { '99': 0.283, '50': 0.135, '90': 0.22 },
    divergence: {
      inputFdMax: 0.543,
      inputFdMean: 0.4,
      outputAnalyticMax: 4.8e-14,
      outputFdMax: 0.146,
      outputFdMean: 0.0481,
    },
    bytes: { sceneJson: 7498, particleFloat32: 980, gridFloat32: 8192 },
    compressionRatio: 8192 / 980,
    condition: 2.38e9,
    method: 'normal equations, sparse LU',
    seconds: 3.36,
    baseline: {
      resolution: [11, 11],
      floats: 242,
      relativeL2: 0.115,
      rms: 0.251,
      max: 0.92,
      percentiles: { '50': 0.0978, '90': 0.45, '99': 0.829 },
      divergenceFdMax: 2.19,
      divergenceFdMean: 0.592,
    },
    sweep: [],
    errorSlice: {
      axis: 'z',
      index: 0,
      count: 1,
      coordinate: 0,
      uAxis: 'x',
      vAxis: 'y',
      uRange: [-1, 1],
      vRange: [-1, 1],
      image: image(1, 1, [0]),
    },
    ...over,
  };
}

const cells = (rows: ReturnType<typeof reportRows>, label: string) => {
  const row = rows.find((r) => r.label === label);
  if (!row) throw new Error(`no row ${label}`);
  return [row.particles, row.baseline];
};

describe('num', () => {
  it.each([
    [0.0699, '0.0699'],
    [0.04, '0.04'],
    [1, '1'],
    [120, '120'],
    [1.5, '1.5'],
    [0, '0'],
    [4.8e-14, '4.80e-14'],
    [2.38e9, '2.38e+9'],
    [-0.25, '-0.25'],
  ])('%s -> %s', (value, text) => expect(num(value)).toBe(text));

  it('shows a dash for what is missing or not finite', () => {
    expect([num(null), num(undefined), num(Number.NaN), num(Infinity)]).toEqual([
      '—',
      '—',
      '—',
      '—',
    ]);
  });
});

describe('reportRows', () => {
  const rows = reportRows(report());

  it(
    'puts the particles next to the baseline for every error measure, percentiles in ' + 'order',
    () => {
      expect(cells(rows, 'Relative L2 error')).toEqual(['0.0699', '0.115']);
      expect(cells(rows, 'RMS error')).toEqual(['0.152', '0.251']);
      expect(cells(rows, 'Max error')).toEqual(['0.301', '0.92']);
      const percentiles = rows.filter((r) => r.label.startsWith('Error, ')).map((r) => r.label);
      expect(percentiles).toEqual([
        'Error, 50th percentile',
        'Error, 90th percentile',
        'Error, 99th percentile',
      ]);
      expect(cells(rows, 'Error, 99th percentile')).toEqual(['0.283', '0.829']);
    },
  );

  it('shows divergence in (same input for both) and out, analytic only for the particles', () => {
    expect(cells(rows, 'max |div u| in (finite differences)')).toEqual(['0.543', '0.543']);
    expect(cells(rows, 'max |div u| out, analytic')).toEqual(['4.80e-14', '—']);
    expect(cells(rows, 'max |div u| out (finite differences)')).toEqual(['0.146', '2.19']);
    expect(cells(rows, 'mean |div u| out (finite differences)')).toEqual(['0.0481', '0.592']);
  });

  it(
    'compares storage: particles vs the baseline grid, bytes and compression ratios from the ' +
      'same input grid',
    () => {
      expect(cells(rows, 'Representation')).toEqual(['49 particles (order 0)', '11 × 11 grid']);
      expect(cells(rows, 'Storage (float32)')).toEqual(['980 B', '968 B']);
      expect(cells(rows, 'Scene JSON')).toEqual(['7,498 B', '—']);
      expect(cells(rows, 'Compression ratio')).toEqual(['8.36 : 1', '8.46 : 1']);
      expect(cells(rows, 'Time')).toEqual(['3.36 s', '—']);
    },
  );

  it(
    'gives the sigma range of an adaptive layout and a dash for a missing condition ' + 'estimate',
    () => {
      const adaptive = reportRows(report({ sigma: 0.3, sigmaRange: [0.1, 0.5], condition: null }));
      expect(cells(adaptive, 'Sigma')[0]).toBe('0.3 (mean; 0.1…0.5)');
      expect(cells(adaptive, 'Condition estimate')[0]).toBe('—');
    },
  );

  it('a baseline without divergence numbers (older server) shows dashes, not NaN', () => {
    const { divergenceFdMax: _a, divergenceFdMean: _b, ...baseline } = report().baseline;
    expect(cells(reportRows(report({ baseline })), 'max |div u| out (finite differences)')).toEqual(
      ['0.146', '—'],
    );
  });
});

describe('verdict', () => {
  it('says which wins at equal storage', () => {
    expect(verdict(report())).toMatch(
      /^The particles beat the downsampled grid at equal storage \(8\.36 : 1\): relative L2 /,
    );
    expect(verdict(report())).toContain('(8.36 : 1): relative L2 0.0699 vs 0.115');
    expect(verdict(report({ relativeL2: 0.2 }))).toMatch(
      /^The downsampled grid is more accurate .*0\.115 vs 0\.2 for the particles/,
    );
  });
});

describe('sweepChartData', () => {
  const row = (sigma: number, holdoutError: number, condition: number | null = 10): SweepRow => ({
    sigma,
    ratio: sigma / 0.5,
    holdoutError,
    trainError: holdoutError * 0.9,
    condition,
  });

  it('sorts by sigma and marks the smallest held-out error as chosen', () => {
    const data = sweepChartData([row(1, 0.3), row(0.25, 0.5), row(0.5, 0.05), row(2, 0.6)]);
    expect(data.sigma).toEqual([0.25, 0.5, 1, 2]);
    expect(data.holdout).toEqual([0.5, 0.05, 0.3, 0.6]);
    expect(data.train[1]).toBeCloseTo(0.045, 12);
    expect(data.chosen).toBe(1);
  });

  it('leaves gaps (null) where a log scale cannot draw: missing condition, zero error', () => {
    const data = sweepChartData([row(0.5, 0, null), row(1, 0.1, 1e6)]);
    expect(data.condition).toEqual([null, 1e6]);
    expect(data.holdout).toEqual([null, 0.1]);
    expect(data.chosen).toBe(0); // a zero held-out error is still the best
  });

  it('an empty sweep (manual sigma) has nothing chosen', () => {
    expect(sweepChartData([])).toEqual({
      sigma: [],
      holdout: [],
      train: [],
      condition: [],
      chosen: -1,
    });
  });

  it(
    'the chart has log scales on x and both y axes, and drops the condition axis when no row ' +
      'has ' +
      'one',
    () => {
      const data = sweepChartData([row(0.5, 0.125), row(1, 0.25)]);
      const options = chartOptions(data, 600, 240);
      expect([
        options.scales!.x.distr,
        options.scales!.err.distr,
        options.scales!.cond.distr,
      ]).toEqual([3, 3, 3]);
      expect(options.series.map((s) => s.label)).toEqual([
        'sigma',
        'held-out error',
        'training error',
        'condition',
      ]);
      expect(chartColumns(data)).toEqual([
        [0.5, 1],
        [0.125, 0.25],
        [0.1125, 0.225],
        [10, 10],
      ]);
      const none = sweepChartData([row(0.5, 0.1, null)]);
      expect(chartOptions(none, 600, 240).series).toHaveLength(3);
      expect(chartColumns(none)).toHaveLength(3);
    },
  );
});

describe('images', () => {
  it(
    'level colours run along viridis (sequential) and coolwarm (diverging, grey at the ' +
      'middle)',
    () => {
      expect(levelColor(0, false)).toEqual([68, 1, 84]);
      expect(levelColor(255, false)).toEqual([253, 231, 37]);
      expect(levelColor(127.5, true)).toEqual([221, 221, 221]);
      expect(levelColor(0, true)).toEqual([59, 76, 192]);
      expect(levelColor(999, true)).toEqual([180, 4, 38]);
    },
  );

  it('pixels put the low end of v at the bottom row of the canvas', () => {
    // 2 x 2: levels[iv * width + iu]; row iv = 0 (bottom) is 0, 255; row iv = 1 (top) is 255, 0
    const px = imagePixels(image(2, 2, [0, 255, 255, 0]));
    const pixel = (row: number, col: number) =>
      Array.from(px.slice((row * 2 + col) * 4, (row * 2 + col) * 4 + 4));
    expect(pixel(0, 0)).toEqual([253, 231, 37, 255]); // top-left = (iu 0, iv 1) = 255
    expect(pixel(1, 0)).toEqual([68, 1, 84, 255]); // bottom-left = (iu 0, iv 0) = 0
    expect(pixel(1, 1)).toEqual([253, 231, 37, 255]);
  });
});

describe('previewRows', () => {
  it('lists the grid, the box and the measured divergence', () => {
    const preview = {
      id: 'f',
      format: 'vti',
      name: 'a.vti',
      dim: 3,
      resolution: [12, 10, 8],
      boundsMin: [-1, -1, 0],
      boundsMax: [1, 1, 2],
      spacing: [1 / 6, 0.2, 0.25],
      maxSpeed: 1.5,
      meanSpeed: 0.75,
      divergence: { fdMax: 4, fdMean: 3.99, relative: 0.44 },
      bytes: 0,
      expiresInSeconds: 3600,
      warnings: [],
      slice: {} as FieldPreview['slice'],
    } satisfies FieldPreview;
    expect(previewRows(preview)).toEqual([
      ['Grid', '12 × 10 × 8 (3D, vti)'],
      ['Box', 'x -1…1, y -1…1, z 0…2'],
      ['max |u|', '1.5'],
      ['mean |u|', '0.75'],
      ['max |div u| (finite differences)', '4'],
      ['mean |div u| (finite differences)', '3.99'],
      ['max |div u| · h / max |u|', '0.44'],
    ]);
  });
});

describe('comparisonTable', () => {
  const entry = (method: string, bytes: number, l2: number, extra = {}) => ({
    method,
    bytes,
    relative_l2: l2,
    max_abs: 10 * l2,
    p50: l2 / 2,
    p90: l2,
    p99: 2 * l2,
    divergence_mean: method === 'particles' ? 1e-3 : 0.04,
    divergence_max: method === 'particles' ? 0.01 : 0.4,
    ...extra,
  });
  const withComparison = report({
    bytes: { jetz: 820, raw: 8192, sceneJson: 7498, particleFloat32: 980, gridFloat32: 8192 },
    comparison: [
      entry('particles', 820, 0.0699),
      entry('linear resample', 800, 0.115, { resolution: [10, 10] }),
      entry('cubic resample', 800, 0.09, { resolution: [10, 10] }),
      entry('zfp', 816, 0.05, { rate: 3.25 }),
    ],
    verdict: 'zfp keeps 1.4x less error than the particles: the least error at this size.',
  });

  it('puts every way of storing the field side by side at its real bytes', () => {
    const table = comparisonTable(withComparison)!;
    expect(table.columns).toEqual([
      'Particles (.jetz)',
      'Linear resample',
      'Cubic resample',
      'zfp',
    ]);
    const values = (label: string) => table.rows.find((r) => r.label === label)!.values;
    expect(values('Bytes')).toEqual(['820 B', '800 B', '800 B', '816 B']);
    expect(values('Ratio (raw float32 : bytes)')).toEqual([
      '9.99 : 1',
      '10.2 : 1',
      '10.2 : 1',
      '10 : 1',
    ]);
    expect(values('Relative L2 error')).toEqual(['0.0699', '0.115', '0.09', '0.05']);
    expect(values('Error, 99th percentile')).toEqual(['0.14', '0.23', '0.18', '0.1']);
    expect(values('mean |div u| (finite differences)')[0]).toBe('0.001');
    expect(values('Stored as')).toEqual([
      '49 particles, order 0',
      '10 × 10 grid',
      '10 × 10 grid',
      '3.25 bits per value',
    ]);
  });

  it('takes the server verdict, and has no table for an older report', () => {
    expect(verdict(withComparison)).toBe(
      'zfp keeps 1.4x less error than the particles: the least error at this size.',
    );
    expect(comparisonTable(report())).toBeNull();
  });

  it('names the .jetz bytes in the details table', () => {
    expect(cells(reportRows(withComparison), 'Storage (.jetz file)')).toEqual(['820 B', '968 B']);
  });

  it('shows what storing added: float16 or float32 mantissas rounded, not full float32', () => {
    const stored = (precision: string, mantissaBits: number) =>
      report({
        storage: {
          format: 'jetz',
          layout: 'lattice',
          precision,
          mantissaBits,
          addedRelativeL2: 3e-5,
        },
      });
    const labels = (r: ProjectionReport) =>
      reportRows(r)
        .map((row) => row.label)
        .filter((label) => label.startsWith('Error added'));
    expect(labels(stored('float16', 23))).toEqual(['Error added by float16']);
    expect(labels(stored('float32', 19))).toEqual(['Error added by 19-bit mantissas']);
    expect(cells(reportRows(stored('float32', 19)), 'Error added by 19-bit mantissas')[0]).toBe(
      num(3e-5),
    );
    expect(labels(stored('float32', 23))).toEqual([]);
  });
});
