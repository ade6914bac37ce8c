// @vitest-environment jsdom
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import type { Job } from '../../../src/api/exportsClient';
import { json, scene3d } from '../fixtures';
import { byText, dialog, found, mount } from '../harness';

const formatsBody = (vdbAvailable: boolean) => ({
  formats: [
    ['npz', 'NumPy archive', false, null],
    ['fga', 'Unreal vector field (FGA)', true, 128],
    ['vf', 'Unity VFX Graph vector field (VF)', true, 65535],
    ['vdb', 'OpenVDB (Houdini, Blender)', true, null],
    ['vti', 'VTK ImageData (ParaView)', false, null],
  ].map(([id, label, needs3D, maxSize]) => ({
    id,
    extension: `.${id}`,
    label,
    kind: 'grid',
    needs3D,
    maxSize,
    mediaType: 'application/octet-stream',
    available: id !== 'vdb' || vdbAvailable,
    reason: id === 'vdb' && !vdbAvailable ? 'the OpenVDB binding is not installed' : '',
    notes: '',
  })),
  presets: ['identity', 'unreal', 'unity', 'houdini', 'blender'].map((id) => ({
    id,
    description: `${id} axes`,
    upAxis: id === 'unreal' ? 'z' : 'y',
    handedness: 'right',
    units: id === 'unreal' ? 'cm' : 'scene',
    gridName: 'velocity',
    lengthScale: id === 'unreal' ? 100 : 1,
    axisMap: id === 'unreal' ? ['x', 'z', 'y'] : ['x', 'y', 'z'],
  })),
  vdb: { available: vdbAvailable, reason: '' },
  jobThresholdVoxels: 64 ** 3,
  maxVoxels: 256 ** 3,
  maxResolution: 1024,
});

const job = (over: Partial<Job>): Job => ({
  id: 'j1',
  kind: 'export-npz',
  status: 'running',
  progress: 0,
  etaSeconds: null,
  elapsedSeconds: 0,
  report: null,
  error: null,
  filename: null,
  cancelRequested: false,
  resultUrl: null,
  ...over,
});

let downloads: { href: string; download: string }[] = [];

beforeEach(() => {
  downloads = [];
  vi.spyOn(HTMLAnchorElement.prototype, 'click').mockImplementation(function (
    this: HTMLAnchorElement,
  ) {
    downloads.push({ href: this.getAttribute('href') ?? '', download: this.download });
  });
  Object.assign(URL, { createObjectURL: vi.fn(() => 'blob:export'), revokeObjectURL: vi.fn() });
});

afterEach(() => vi.restoreAllMocks());

async function openExport(routes: Parameters<typeof mount>[0], vdb = true) {
  const env = mount(
    { 'GET /api/exports/formats': () => json(200, formatsBody(vdb)), ...routes },
    scene3d(),
  );
  byText<HTMLButtonElement>(env.root, 'nav button', 'Export').click();
  const dlg = dialog(env.root, 'export-dialog');
  await vi.waitFor(() =>
    expect(
      dlg.querySelector<HTMLSelectElement>('select[name="target"]')!.options.length,
    ).toBeGreaterThan(0),
  );
  return {
    ...env,
    dlg,
    select: (name: string) => dlg.querySelector<HTMLSelectElement>(`select[name="${name}"]`)!,
  };
}

function choose(select: HTMLSelectElement, value: string): void {
  select.value = value;
  select.dispatchEvent(new Event('change'));
}

describe('ExportDialog', () => {
  it('greys out VDB targets with the reason when the server cannot write VDB', async () => {
    const { dlg, select } = await openExport({}, false);
    const options = Array.from(select('target').options);
    const vdb = options.filter((o) => o.value === 'houdini' || o.value === 'blender');
    expect(vdb.map((o) => o.disabled)).toEqual([true, true]);
    expect(vdb[0].textContent).toBe('Houdini — OpenVDB (unavailable)');
    expect(found(dlg, '[data-testid="export-unavailable"]').textContent).toContain(
      'the OpenVDB binding is not installed',
    );
    expect(options.find((o) => o.value === 'unreal')!.disabled).toBe(false);
  });

  it(
    'picks and shows the axis preset of the target, and offers resampling past 128 for ' + 'Unreal',
    async () => {
      const { dlg, select } = await openExport({});
      choose(select('target'), 'unreal');
      expect(select('preset').value).toBe('unreal');
      expect(found(dlg, '[data-testid="export-axes"]').textContent).toBe(
        'host (x, y, z) = our (x, z, y); Z-up, right-handed, lengths ×100 (cm)',
      );
      const x = dlg.querySelector<HTMLInputElement>('input[name="resolution-x"]')!;
      x.value = '256';
      x.dispatchEvent(new Event('input'));
      const messages = found(dlg, '[data-testid="export-messages"]');
      expect(messages.querySelector('[data-code="fga-size"]')).not.toBeNull();
      expect(messages.querySelector('[data-code="half-float"]')).not.toBeNull();
      byText<HTMLButtonElement>(messages, 'button', 'Resample to 128').click();
      const values = ['x', 'y', 'z'].map((a) =>
        Number(dlg.querySelector<HTMLInputElement>(`input[name="resolution-${a}"]`)!.value),
      );
      expect(values).toEqual([128, 16, 16]);
      expect(messages.querySelector('[data-code="fga-size"]')).toBeNull();
      choose(select('target'), 'unity');
      expect(select('preset').value).toBe('unity');
      expect(messages.querySelector('[data-code="unity-signed"]')!.textContent).toContain(
        '"Signed"',
      );
      choose(select('target'), 'houdini');
      expect(found(dlg, '[data-testid="export-axes"]').textContent).toBe(
        'host (x, y, z) = our (x, y, z); Y-up, right-handed; grid "velocity"',
      );
    },
  );

  it('downloads a small export directly and shows the divergence report', async () => {
    const report = {
      format: 'npz',
      resolution: [64, 32, 32],
      fdMaxAbsDiv: 0.0183,
      fdMeanAbsDiv: 0.00107,
      analyticMaxAbsDiv: 2.2e-16,
      maxSpeed: 0.99,
      warnings: ['careful'],
      notes: [],
    };
    const { dlg, server, select } = await openExport({
      'POST /api/exports': () =>
        new Response('PK', {
          status: 200,
          headers: {
            'Content-Disposition': 'attachment; filename="field.npz"',
            'X-Jetfield-Report': JSON.stringify(report),
          },
        }),
    });
    choose(select('target'), 'numpy');
    byText<HTMLButtonElement>(dlg, 'button', 'Export').click();
    await vi.waitFor(() =>
      expect(downloads).toEqual([{ href: 'blob:export', download: 'field.npz' }]),
    );
    expect(server.calls.find((c) => c.method === 'POST')!.body).toEqual({
      scene: scene3d(),
      format: 'npz',
      preset: 'identity',
      normalize: false,
      resolution: [64, 32, 32],
    });
    const shown = found(dlg, '[data-testid="export-report"]');
    expect(shown.textContent).toContain('max |div u| on the grid (finite differences)0.0183');
    expect(shown.textContent).toContain('max |div u| of the analytic field2.20e-16');
    expect(shown.textContent).toContain('careful');
    // another target: the report of the previous one's file goes
    choose(select('target'), 'houdini');
    expect(shown.textContent).toBe('');
  });

  it('follows a big export job with progress and ETA, and cancels it', async () => {
    let polls = 0;
    let cancelled = false;
    const { dlg, server, select } = await openExport({
      'POST /api/exports': () => json(202, job({ status: 'queued' })),
      'GET /api/jobs/j1': () => {
        polls += 1;
        if (cancelled)
          return json(200, job({ status: 'cancelled', progress: 0.3, cancelRequested: true }));
        return json(200, job({ progress: Math.min(0.3, polls * 0.1), etaSeconds: 20 }));
      },
      'DELETE /api/jobs/j1': () => {
        cancelled = true;
        return json(200, job({ progress: 0.3, cancelRequested: true }));
      },
    });
    choose(select('target'), 'numpy');
    const x = dlg.querySelector<HTMLInputElement>('input[name="resolution-x"]')!;
    x.value = '400';
    x.dispatchEvent(new Event('input'));
    expect(dlg.querySelector('[data-code="job"]')).not.toBeNull();
    byText<HTMLButtonElement>(dlg, 'button', 'Export (background job)').click();
    const text = found(dlg, '[data-testid="export-progress-text"]');
    await vi.waitFor(() => expect(text.textContent).toBe('Running: 30% — about 20 s left'));
    expect(dlg.querySelector<HTMLProgressElement>('progress')!.value).toBeCloseTo(0.3, 6);
    byText<HTMLButtonElement>(dlg, 'button', 'Cancel export').click();
    await vi.waitFor(() => expect(text.textContent).toBe('Cancelled at 30%'));
    expect(server.calls.some((c) => c.method === 'DELETE' && c.url === '/api/jobs/j1')).toBe(true);
    expect(downloads).toEqual([]);
  });

  it('downloads the file of a finished job from its result URL', async () => {
    const done = job({
      status: 'done',
      progress: 1,
      etaSeconds: 0,
      elapsedSeconds: 2,
      filename: 'big.npz',
      resultUrl: '/api/jobs/j1/result',
      report: { format: 'npz', fdMaxAbsDiv: 0.01 },
    });
    const { dlg, select } = await openExport({
      'POST /api/exports': () => json(202, job({ status: 'queued' })),
      'GET /api/jobs/j1': () => json(200, done),
    });
    choose(select('target'), 'numpy');
    const x = dlg.querySelector<HTMLInputElement>('input[name="resolution-x"]')!;
    x.value = '400';
    x.dispatchEvent(new Event('input'));
    byText<HTMLButtonElement>(dlg, 'button', 'Export (background job)').click();
    await vi.waitFor(() =>
      expect(downloads).toEqual([{ href: '/api/jobs/j1/result', download: 'big.npz' }]),
    );
    expect(found(dlg, '[data-testid="export-progress-text"]').textContent).toBe('Done in 2 s');
  });
});
