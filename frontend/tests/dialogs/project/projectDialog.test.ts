// @vitest-environment jsdom
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import type { Job } from '../../../src/api/exportsClient';
import type { FieldPreview, ProjectionReport } from '../../../src/api/projectClient';
import { json, VECTOR_SCENE } from '../fixtures';
import { byText, dialog, mount } from '../harness';

const image = (w: number, h: number, symmetric = false) => ({
  width: w,
  height: h,
  min: 0,
  max: 2,
  symmetric,
  levels: Array.from({ length: w * h }, (_, i) => i % 256),
});

const preview: FieldPreview = {
  id: 'f1',
  format: 'npz',
  name: 'vortex.npz',
  dim: 2,
  resolution: [4, 3],
  boundsMin: [-1, -1],
  boundsMax: [1, 1],
  spacing: [0.5, 2 / 3],
  maxSpeed: 2,
  meanSpeed: 1,
  divergence: { fdMax: 0.5, fdMean: 0.4, relative: 0.08 },
  bytes: 192,
  expiresInSeconds: 3600,
  warnings: ['the field is far from divergence-free'],
  slice: {
    axis: 'z',
    index: 0,
    count: 1,
    coordinate: 0,
    uAxis: 'x',
    vAxis: 'y',
    uRange: [-1, 1],
    vRange: [-1, 1],
    speed: image(4, 3),
    divergence: image(4, 3, true),
    streamlines: [
      {
        points: [
          [0, 0],
          [0.5, 0.5],
        ],
      },
      {
        points: [
          [-0.5, 0],
          [-0.5, 0.5],
        ],
      },
    ],
  },
};

const report = {
  layout: 'grid',
  order: 0,
  particles: 4,
  sigma: 0.5,
  sigmaRange: [0.5, 0.5],
  spacing: 1,
  relativeL2: 0.05,
  rms: 0.1,
  max: 0.2,
  percentiles: { '50': 0.05, '90': 0.1, '99': 0.15 },
  divergence: {
    inputFdMax: 0.5,
    inputFdMean: 0.4,
    outputAnalyticMax: 1e-14,
    outputFdMax: 0.1,
    outputFdMean: 0.01,
  },
  bytes: { sceneJson: 600, particleFloat32: 80, gridFloat32: 96 },
  compressionRatio: 1.2,
  condition: 100,
  method: 'normal equations',
  seconds: 0.5,
  baseline: {
    resolution: [2, 2],
    floats: 8,
    relativeL2: 0.3,
    rms: 0.4,
    max: 0.9,
    percentiles: { '50': 0.3, '90': 0.5, '99': 0.8 },
    divergenceFdMax: 1,
    divergenceFdMean: 0.5,
  },
  sweep: [
    { sigma: 0.25, ratio: 0.5, holdoutError: 0.2, trainError: 0.1, condition: 10 },
    { sigma: 0.5, ratio: 1, holdoutError: 0.05, trainError: 0.04, condition: 100 },
  ],
  errorSlice: {
    axis: 'z',
    index: 0,
    count: 1,
    coordinate: 0,
    uAxis: 'x',
    vAxis: 'y',
    uRange: [-1, 1],
    vRange: [-1, 1],
    image: image(4, 3),
  },
} satisfies ProjectionReport;

const job = (over: Partial<Job>): Job => ({
  id: 'p1',
  kind: 'projection',
  status: 'running',
  progress: 0,
  etaSeconds: null,
  elapsedSeconds: 0,
  report: null,
  error: null,
  filename: null,
  cancelRequested: false,
  resultUrl: '/api/jobs/p1/result',
  ...over,
});

const fitted = {
  ...VECTOR_SCENE,
  particles: Array.from({ length: 4 }, (_, i) => ({
    position: [i / 4, 0],
    sigma: 0.5,
    order: 0,
    momentum: [1, 0],
  })),
};

beforeEach(() => {
  // jsdom has no 2D canvas; the dialog draws nothing then (the images are checked in the browser
  // tests)
  vi.spyOn(HTMLCanvasElement.prototype, 'getContext').mockImplementation(() => null);
});

afterEach(() => vi.restoreAllMocks());

function choose(input: HTMLInputElement, file: File): void {
  Object.defineProperty(input, 'files', { value: [file], configurable: true });
  input.dispatchEvent(new Event('change'));
}

async function openWith(routes: Parameters<typeof mount>[0]) {
  const env = mount(routes, VECTOR_SCENE);
  byText<HTMLButtonElement>(env.root, 'nav button', 'Project field').click();
  const dlg = dialog(env.root, 'project-dialog');
  const q = <E extends Element = HTMLElement>(testId: string) =>
    dlg.querySelector<E>(`[data-testid="${testId}"]`)!;
  return { ...env, dlg, q };
}

describe('ProjectDialog', () => {
  it(
    'imports a file, shows the preview, runs the job to done, shows the report and opens the ' +
      'result as one scene load',
    async () => {
      let polls = 0;
      const env = await openWith({
        'POST /api/fields': () => json(201, preview),
        'POST /api/projections': () => json(202, job({ status: 'queued' })),
        'GET /api/jobs/p1': () =>
          ++polls < 3
            ? json(200, job({ progress: 0.4 * polls, etaSeconds: 3 }))
            : json(
                200,
                job({
                  status: 'done',
                  progress: 1,
                  report: report as unknown as Job['report'],
                  elapsedSeconds: 2,
                }),
              ),
        'GET /api/jobs/p1/result': () => json(200, fitted),
      });
      const { dlg, q, server, ctx } = env;
      choose(q<HTMLInputElement>('project-file'), new File(['PK..'], 'vortex.npz'));
      await vi.waitFor(() => expect(q('project-preview').hidden).toBe(false));
      expect(server.calls[0].url).toBe('/api/fields?format=npz&name=vortex.npz');
      expect(q('project-preview-table').textContent).toContain('4 × 3 (2D, npz)');
      expect(q('project-warnings').textContent).toBe('the field is far from divergence-free');
      expect(q('project-preview-slice-canvas').dataset.lines).toBe('2');
      expect(q('project-summary').textContent).toBe(
        'grid layout, about 1 particle (1 per 4² voxels), automatic sigma (sweep), order 0',
      );

      (dlg.querySelector('input[name="particles"]') as HTMLInputElement).value = '4';
      byText<HTMLButtonElement>(dlg, 'button', 'Project').click();
      await vi.waitFor(() => expect(q('project-results').hidden).toBe(false));
      const post = server.calls.find(
        (c) => c.method === 'POST' && c.url.startsWith('/api/projections'),
      )!;
      expect(Object.fromEntries(new URL(post.url, 'http://x').searchParams)).toEqual({
        layout: 'grid',
        order: '0',
        particles: '4',
        ridge: '1e-8',
        field: 'f1',
      });
      expect(q('project-progress-text').textContent).toBe('Done in 2 s');
      expect(q('project-verdict').textContent).toContain('The particles beat the downsampled grid');
      const first = q('project-report').querySelector('tbody tr')!;
      expect(Array.from(first.children).map((c) => c.textContent)).toEqual([
        'Relative L2 error',
        '0.05',
        '0.3',
      ]);
      await vi.waitFor(() => expect(q('project-sweep').dataset.points).toBe('2'));
      expect(q('project-sweep').dataset.chosen).toBe('0.5');
      expect(q('project-error-slice-canvas').dataset.width).toBe('4');

      byText<HTMLButtonElement>(dlg, 'button', 'Open in editor').click();
      await vi.waitFor(() => expect(ctx.replaceScene).toHaveBeenCalledTimes(1));
      expect(ctx.replaceScene).toHaveBeenCalledWith(
        expect.objectContaining({ particles: fitted.particles }),
        'Open projection of vortex.npz',
      );
      expect(dlg.open).toBe(false);
    },
  );

  it('shows an import refusal in place and keeps the form hidden', async () => {
    const { q } = await openWith({
      'POST /api/fields': () => json(422, { detail: { path: '', message: 'axis z has 1 sample' } }),
    });
    choose(q<HTMLInputElement>('project-file'), new File(['x'], 'flat.vdb'));
    await vi.waitFor(() => expect(q('project-error').hidden).toBe(false));
    expect(q('project-error').textContent).toBe(
      'flat.vdb was not imported: server error 422: axis z has 1 sample',
    );
    expect(q('project-preview').hidden).toBe(true);
  });

  it('asks for the format of a file with an unknown extension instead of guessing', async () => {
    const { q, server } = await openWith({});
    choose(q<HTMLInputElement>('project-file'), new File(['x'], 'field.bin'));
    expect(q('project-error').textContent).toBe(
      'field.bin: unknown extension; choose its format, then Import',
    );
    expect(server.calls).toHaveLength(0);
  });

  it('names a bad option next to the form and does not start a job', async () => {
    const { dlg, q, server } = await openWith({ 'POST /api/fields': () => json(201, preview) });
    choose(q<HTMLInputElement>('project-file'), new File(['PK'], 'vortex.npz'));
    await vi.waitFor(() => expect(q('project-preview').hidden).toBe(false));
    const sigmaMode = dlg.querySelector<HTMLSelectElement>('select[name="sigmaMode"]')!;
    sigmaMode.value = 'manual';
    sigmaMode.dispatchEvent(new Event('change'));
    expect(q('project-form-error').textContent).toBe(
      'Sigma must be a number > 0 (or choose auto), got ""',
    );
    expect(byText<HTMLButtonElement>(dlg, 'button', 'Project').disabled).toBe(true);
    expect(dlg.querySelector('input[name="sigma"]')!.hasAttribute('aria-invalid')).toBe(true);
    expect(server.calls.filter((c) => c.url.startsWith('/api/projections'))).toHaveLength(0);
  });

  it('cancels a running job and says so; a failed job shows its error in place', async () => {
    let cancelled = false;
    let failing = false;
    const { dlg, q, server } = await openWith({
      'POST /api/fields': () => json(201, preview),
      'POST /api/projections': () => json(202, job({ status: 'queued' })),
      'GET /api/jobs/p1': () => {
        if (failing)
          return json(
            200,
            job({
              status: 'failed',
              error: 'the field is zero everywhere: there is nothing to fit',
            }),
          );
        return json(
          200,
          cancelled
            ? job({ status: 'cancelled', progress: 0.4, cancelRequested: true })
            : job({ progress: 0.4 }),
        );
      },
      'DELETE /api/jobs/p1': () => {
        cancelled = true;
        return json(200, job({ progress: 0.4, cancelRequested: true }));
      },
    });
    choose(q<HTMLInputElement>('project-file'), new File(['PK'], 'vortex.npz'));
    await vi.waitFor(() => expect(q('project-preview').hidden).toBe(false));
    byText<HTMLButtonElement>(dlg, 'button', 'Project').click();
    await vi.waitFor(() =>
      expect(q('project-progress-text').textContent).toBe('Running: 40% — estimating time left'),
    );
    byText<HTMLButtonElement>(dlg, 'button', 'Cancel projection').click();
    await vi.waitFor(() => expect(q('project-progress-text').textContent).toBe('Cancelled at 40%'));
    expect(server.calls.some((c) => c.method === 'DELETE' && c.url === '/api/jobs/p1')).toBe(true);
    expect(byText<HTMLButtonElement>(dlg, 'button', 'Project').disabled).toBe(false);

    failing = true;
    byText<HTMLButtonElement>(dlg, 'button', 'Project').click();
    await vi.waitFor(() =>
      expect(q('project-error').textContent).toBe(
        'Projection failed: the field is zero everywhere: there is nothing to fit',
      ),
    );
  });

  it(
    'fits to a ratio of real bytes, shows the comparison at equal bytes and downloads the .jetz ' +
      'file',
    async () => {
      const file = new Uint8Array([80, 75, 3, 4, 1, 2, 3]); // "PK.." and a few bytes
      const entry = (method: string, bytes: number, l2: number) => ({
        method,
        bytes,
        relative_l2: l2,
        max_abs: l2,
        p50: l2,
        p90: l2,
        p99: l2,
        divergence_mean: 0.1,
        divergence_max: 0.2,
      });
      const ratioReport = {
        ...report,
        bytes: { ...report.bytes, jetz: 10, raw: 96 },
        compressionRatio: 9.6,
        comparison: [
          entry('particles', 10, 0.05),
          entry('linear resample', 8, 0.3),
          entry('cubic resample', 8, 0.2),
          entry('zfp', 10, 0.1),
        ],
        verdict: 'The particles keep the least error at 10 B (5% relative L2).',
        jetz: {
          filename: 'projection.jetz',
          mediaType: 'application/vnd.jetfield.jetz+zip',
          bytes: file.length,
          base64: btoa(String.fromCharCode(...file)),
        },
        ratio: { target: 10, budget: 9, file: 10, achieved: 9.6 },
      } satisfies ProjectionReport;
      const { dlg, q, server, ctx } = await openWith({
        'POST /api/fields': () => json(201, preview),
        'POST /api/projections': () => json(202, job({ status: 'queued' })),
        'GET /api/jobs/p1': () =>
          json(
            200,
            job({ status: 'done', progress: 1, report: ratioReport as unknown as Job['report'] }),
          ),
      });
      choose(q<HTMLInputElement>('project-file'), new File(['PK..'], 'vortex.npz'));
      await vi.waitFor(() => expect(q('project-preview').hidden).toBe(false));
      const mode = dlg.querySelector<HTMLSelectElement>('select[name="ratioMode"]')!;
      mode.value = '10';
      mode.dispatchEvent(new Event('change'));
      expect(dlg.querySelector<HTMLInputElement>('input[name="particles"]')!.disabled).toBe(true);
      expect(dlg.querySelector<HTMLSelectElement>('select[name="order"]')!.disabled).toBe(true);
      expect(q('project-summary').textContent).toContain('a .jetz file of about 10 bytes');
      byText<HTMLButtonElement>(dlg, 'button', 'Project').click();
      await vi.waitFor(() => expect(q('project-results').hidden).toBe(false));
      const post = server.calls.find((c) => c.url.startsWith('/api/projections'))!;
      const sent = Object.fromEntries(new URL(post.url, 'http://x').searchParams);
      expect(sent).toMatchObject({ ratio: '10', precision: 'float32', layout: 'grid' });
      // the count and the order are the server's to choose for the bytes
      expect(sent).not.toHaveProperty('particles');
      expect(sent).not.toHaveProperty('order');
      expect(q('project-verdict').textContent).toBe(ratioReport.verdict);
      expect(q('project-storage').textContent).toBe(
        '.jetz file: 10 bytes (float32), 9.60 : 1 against the 96 bytes of raw float32 samples ' +
          '(asked 10 : 1).',
      );
      const head = Array.from(q('project-comparison').querySelectorAll('thead th')).map(
        (c) => c.textContent,
      );
      expect(head).toEqual([
        'Measure',
        'Particles (.jetz)',
        'Linear resample',
        'Cubic resample',
        'zfp',
      ]);
      const l2 = Array.from(q('project-comparison').querySelectorAll('tbody tr')).find(
        (r) => r.querySelector('th')!.textContent === 'Relative L2 error',
      )!;
      expect(Array.from(l2.querySelectorAll('td')).map((c) => c.textContent)).toEqual([
        '0.05',
        '0.3',
        '0.2',
        '0.1',
      ]);

      const blobs: Blob[] = [];
      const names: string[] = [];
      Object.assign(URL, {
        createObjectURL: (blob: Blob) => (blobs.push(blob), 'blob:jetz'),
        revokeObjectURL: () => undefined,
      });
      vi.spyOn(HTMLAnchorElement.prototype, 'click').mockImplementation(function (
        this: HTMLAnchorElement,
      ) {
        names.push(this.download);
      });
      q<HTMLButtonElement>('project-download').click();
      expect(names).toEqual(['vortex.jetz']);
      // jsdom's Blob has no arrayBuffer(); its FileReader reads it
      const content = await new Promise<ArrayBuffer>((done) => {
        const reader = new FileReader();
        reader.onload = () => done(reader.result as ArrayBuffer);
        reader.readAsArrayBuffer(blobs[0]);
      });
      expect(new Uint8Array(content)).toEqual(file);
      expect(blobs[0].type).toBe('application/vnd.jetfield.jetz+zip');
      expect(ctx.replaceScene).not.toHaveBeenCalled();
    },
  );
});
