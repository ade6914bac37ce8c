// @vitest-environment jsdom
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { projectionReport, type ProjectionReport } from '../../../src/api/projectClient';
import { ErrorSliceView } from '../../../src/dialogs/project/projectErrorSlice';

const image = (w: number, h: number) => ({
  width: w,
  height: h,
  min: 0,
  max: 0.2,
  symmetric: false,
  levels: Array.from({ length: w * h }, (_, i) => i % 256),
});

const placement = { axis: 'z', index: 0, count: 1, coordinate: 0, uAxis: 'x', vAxis: 'y' } as const;

/** What the view and the client's check read of a report. */
const base = {
  relativeL2: 0.1,
  rms: 0.1,
  max: 0.2,
  particles: 8,
  sigma: 1,
  divergence: {},
  bytes: {},
  baseline: { relativeL2: 0.1, rms: 0.1, max: 0.1, resolution: [2, 2], floats: 8 },
  sweep: [],
};

const report2d = {
  ...base,
  errorSlice: { ...placement, uRange: [-1, 1], vRange: [-1, 1], image: image(4, 3) },
} as unknown as ProjectionReport;

/** A 4 × 3 × 6 field sent as 4 × 3 × 3 blocks of two z samples; voxel (i, j, k) = 60 k + i. */
function report3d(levels?: string): ProjectionReport {
  const bytes = new Uint8Array(4 * 3 * 3);
  for (let i = 0; i < 4; i++)
    for (let j = 0; j < 3; j++) for (let k = 0; k < 3; k++) bytes[(i * 3 + j) * 3 + k] = 60 * k + i;
  return {
    ...report2d,
    errorSlice: { ...report2d.errorSlice, index: 3, count: 6, coordinate: 0.5 },
    errorVolume: {
      resolution: [4, 3, 3],
      fieldResolution: [4, 3, 6],
      block: [1, 1, 2],
      boundsMin: [-1, -1, -3],
      boundsMax: [1, 1, 3],
      max: 0.2,
      encoding: 'uint8-base64',
      levels: levels ?? Buffer.from(bytes).toString('base64'),
    },
  } as unknown as ProjectionReport;
}

beforeEach(() => {
  // jsdom has no 2D canvas: the view records what it would draw in data attributes
  vi.spyOn(HTMLCanvasElement.prototype, 'getContext').mockImplementation(() => null);
});
afterEach(() => vi.restoreAllMocks());

function mounted() {
  const view = new ErrorSliceView(document);
  document.body.append(view.element);
  const q = <E extends HTMLElement>(id: string) =>
    view.element.querySelector<E>(`[data-testid="${id}"]`)!;
  const controls = q('project-error-axis').closest('div')!;
  return { view, q, controls };
}

describe('ErrorSliceView', () => {
  it('cuts the 3D error volume on any axis and index without asking the server', () => {
    const { view, q, controls } = mounted();
    view.show(projectionReport(report3d()));
    expect(controls.hidden).toBe(false);
    const figure = q('project-error-slice');
    const canvas = q('project-error-slice-canvas');
    const slider = q<HTMLInputElement>('project-error-index');
    // first the middle z sample (3, in block 1: samples 2-3 at z = -0.5 .. 0.5)
    expect([figure.dataset.axis, figure.dataset.index, slider.max]).toEqual(['z', '1', '2']);
    expect(q('project-error-where').textContent).toBe('z = 0.00 (index 1 of 3)');
    expect(q('project-error-slice-caption').textContent).toContain('(samples 2–3 of 6)');
    expect(q('project-error-note').textContent).toContain('largest error of a 1 × 1 × 2 block');
    expect([canvas.dataset.width, canvas.dataset.height, canvas.dataset.max]).toEqual([
      '4',
      '3',
      '0.2',
    ]);

    slider.value = '2';
    slider.dispatchEvent(new Event('input'));
    expect(q('project-error-where').textContent).toBe('z = 2.00 (index 2 of 3)');
    // voxel (3, j, 2) = 123 is this slice's largest
    expect(q('project-error-slice-caption').textContent).toContain(
      `max ${((123 / 255) * 0.2).toPrecision(3)} here, 0.200 over the field`,
    );

    const axis = q<HTMLSelectElement>('project-error-axis');
    axis.value = 'x';
    axis.dispatchEvent(new Event('change'));
    expect([figure.dataset.axis, figure.dataset.index, slider.max]).toEqual(['x', '2', '3']);
    expect([canvas.dataset.width, canvas.dataset.height]).toEqual(['3', '3']);
    expect(q('project-error-where').textContent).toBe('x = 0.250 (index 2 of 4)');
  });

  it('shows a 2D field whole, with no slice controls', () => {
    const { view, q, controls } = mounted();
    view.show(projectionReport(report2d));
    expect(controls.hidden).toBe(true);
    expect(q('project-error-slice-canvas').dataset.width).toBe('4');
    expect(q('project-error-slice-caption').textContent).toBe(
      'Error of the particles on the whole 2D field; max 0.200.',
    );
    expect(q('project-error-note').textContent).toBe('');
  });
});

describe('projectionReport', () => {
  it('refuses an error volume whose levels do not fill its resolution', () => {
    expect(() => projectionReport(report3d(Buffer.from([1, 2, 3]).toString('base64')))).toThrow(
      'report.errorVolume.levels does not hold 4 × 3 × 3 bytes',
    );
  });

  it('refuses an error volume of another encoding', () => {
    const r = report3d();
    const bad = { ...r, errorVolume: { ...r.errorVolume, encoding: 'float32' } };
    expect(() => projectionReport(bad)).toThrow(
      'report.errorVolume.encoding is "float32", not uint8-base64',
    );
  });
});
