// @vitest-environment jsdom
import { afterEach, describe, expect, it, vi } from 'vitest';
import type { DeformationRequest } from '../../../src/api/deformationsClient';
import { ApiError } from '../../../src/api/errors';
import type { Job } from '../../../src/api/exportsClient';
import { deformationRows, FrameExportSection } from '../../../src/dialogs/frame/frameExport';
import type { FrameFile } from '../../../src/dialogs/frame/frameFile';
import { MessageLine } from '../../../src/dialogs/messageLine';
import type { JetfieldScene } from '../../../src/model/generated/scene';

const SCENE = {
  schemaVersion: 1,
  dim: 2,
  kernel: { a: 1 },
  bounds: { min: [-1, -1], max: [1, 1] },
  particles: [],
  elements: [],
} as unknown as JetfieldScene;

const FILE: FrameFile = { name: 'smoke.npz', format: 'npz', bytes: new Uint8Array([1, 2, 3]) };

const REPORT = {
  time: 1.5,
  steps: 16,
  method: 'grid',
  detQ: { min: 0.9999, max: 1.0001 },
  maxDisplacement: 0.42,
  mass: { density: { before: 3.1, after: 3.1, relativeChange: 1.2e-5 } },
  divergence: { before: { max: 0.01, mean: 0.001 }, after: { max: 0.011, mean: 0.001 } },
  map: { maxError: 1e-5, mapTolerance: 1e-3 },
  format: 'npz',
  filename: 'smoke-deformed.npz',
};

const EXPORTED = 'Exported smoke-deformed.npz';

const job = (status: Job['status'], extra: Partial<Job> = {}): Job => ({
  id: 'j1',
  kind: 'deformation',
  status,
  progress: status === 'done' ? 1 : 0.5,
  etaSeconds: null,
  elapsedSeconds: 1,
  report: null,
  error: null,
  filename: null,
  cancelRequested: false,
  resultUrl: null,
  ...extra,
});

/** A server with one frame store and one job, run by the test (the client's seam). */
function fakeClient(options: { forgetFirst?: boolean; final?: Job } = {}) {
  const started: DeformationRequest[] = [];
  let uploads = 0;
  let cancelled = false;
  let polls = 0;
  let forget = options.forgetFirst ?? false;
  const client = {
    uploadFrame: vi.fn(async () => ({
      id: `f${++uploads}`,
      dim: 2,
      resolution: [4, 4],
      boundsMin: [-1, -1],
      boundsMax: [1, 1],
    })),
    start: vi.fn(async (request: DeformationRequest) => {
      if (forget) {
        forget = false;
        throw new ApiError(404, 'no field f1', '/field');
      }
      started.push(request);
      return job('queued');
    }),
    job: vi.fn(async () => {
      polls += 1;
      if (cancelled) return job('cancelled');
      if (options.final && polls > 1) return options.final;
      return job('running');
    }),
    cancel: vi.fn(async () => {
      cancelled = true;
      return job('running', { cancelRequested: true });
    }),
    resultUrl: (id: string) => `/api/jobs/${id}/result`,
  };
  return { client, started, uploads: () => uploads };
}

function mount(client: ReturnType<typeof fakeClient>['client'], file: FrameFile | null) {
  document.body.replaceChildren();
  const notify = vi.fn();
  const messages = new MessageLine(document, notify);
  const source = { currentFile: file, editTime: 1.5 };
  // a macrotask between polls, so that vi.waitFor's timers run
  const sleep = () => new Promise<void>((resolve) => setTimeout(resolve, 0));
  const section = new FrameExportSection(document, source, client, () => SCENE, messages, sleep);
  document.body.append(section.element);
  section.opened();
  const button = section.element.querySelector('button.jf-primary') as HTMLButtonElement;
  return { section, notify, button };
}

describe('FrameExportSection', () => {
  afterEach(() => vi.restoreAllMocks());

  it('with no frame loaded, says where to load one and cannot export', () => {
    const { client } = fakeClient();
    const { section, button } = mount(client, null);
    expect(button.disabled).toBe(true);
    expect(section.element.textContent).toContain('Load a frame');
  });

  it('uploads the frame, starts the job with T and the format, downloads the result', async () => {
    const done = job('done', { report: REPORT, filename: 'smoke-deformed.npz' });
    const { client, started } = fakeClient({ final: done });
    const { section, notify, button } = mount(client, FILE);
    expect(section.element.textContent).toContain('smoke.npz');
    expect(section.element.textContent).toContain('T = 1.5');
    const clicks: string[] = [];
    // the download's anchor: recorded, not followed (jsdom does not navigate)
    vi.spyOn(HTMLAnchorElement.prototype, 'click').mockImplementation(function (
      this: HTMLAnchorElement,
    ) {
      clicks.push(this.href);
    });
    button.click();
    await vi.waitFor(() => expect(notify).toHaveBeenCalledWith(EXPORTED, 'info'));
    expect(started).toEqual([{ scene: SCENE, time: 1.5, format: 'npz', field: 'f1' }]);
    expect(clicks.some((href) => href.endsWith('/api/jobs/j1/result'))).toBe(true);
    const report = section.element.querySelector('[data-testid="frame-export-report"]')!;
    expect(report.textContent).toContain('Mass change (density)');
    expect(report.textContent).toContain('0.999900 – 1.00010');
    expect(button.disabled).toBe(false);
  });

  it('uploads again once when the server forgot the frame (404)', async () => {
    const { client, started, uploads } = fakeClient({ forgetFirst: true, final: job('done') });
    const { notify, button } = mount(client, FILE);
    button.click();
    await vi.waitFor(() => expect(notify).toHaveBeenCalledWith(EXPORTED, 'info'));
    expect(uploads()).toBe(2);
    expect(started.map((r) => r.field)).toEqual(['f2']);
  });

  it('Cancel stops the job and says so', async () => {
    const { client } = fakeClient();
    const { section, notify, button } = mount(client, FILE);
    button.click();
    const cancel = Array.from(section.element.querySelectorAll('button')).find(
      (b) => b.textContent === 'Cancel deformation',
    )!;
    const progress = section.element.querySelector<HTMLElement>(
      '[data-testid="frame-export-progress"]',
    )!;
    await vi.waitFor(() => expect(progress.dataset.status).toBe('running'));
    cancel.click();
    await vi.waitFor(() => expect(notify).toHaveBeenCalledWith('Frame export cancelled', 'info'));
    expect(client.cancel).toHaveBeenCalledWith('j1');
  });

  it('report rows: signed mass change per scalar, det Q range, T and the method', () => {
    const rows = Object.fromEntries(deformationRows(REPORT));
    expect(rows['Mass change (density)']).toBe('+0.00120 %');
    expect(rows['Largest displacement']).toBe('0.4200');
    expect(rows['T, steps']).toBe('1.5, 16 (grid)');
  });
});
