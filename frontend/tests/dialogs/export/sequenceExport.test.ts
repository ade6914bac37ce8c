// @vitest-environment jsdom
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { DynamicsClient } from '../../../src/api/dynamicsClient';
import { ExportsClient, type Job } from '../../../src/api/exportsClient';
import { SequenceExportSection } from '../../../src/dialogs/export/sequenceExport';
import { MessageLine } from '../../../src/dialogs/messageLine';
import { fakeServer, json, scene3d } from '../fixtures';
import { byText, found } from '../harness';

const job = (over: Partial<Job>): Job => ({
  id: 's1', kind: 'sequence-npz', status: 'running', progress: 0, etaSeconds: null,
  elapsedSeconds: 0, report: null, error: null, filename: null, cancelRequested: false,
  resultUrl: null, ...over,
});  // prettier-ignore

let downloads: { href: string; download: string }[] = [];

beforeEach(() => {
  downloads = [];
  vi.spyOn(HTMLAnchorElement.prototype, 'click').mockImplementation(function (
    this: HTMLAnchorElement,
  ) {
    downloads.push({ href: this.getAttribute('href') ?? '', download: this.download });
  });
});

afterEach(() => vi.restoreAllMocks());

/** What the rest of the Export dialog and the Motion panel say (tests change it). */
const placed: { preset: string; bounds: { min: number[]; max: number[] } | null; blend: number } =
  { preset: 'identity', bounds: null, blend: 0 };

function section(routes: Parameters<typeof fakeServer>[0]) {
  const server = fakeServer(routes);
  const notify = vi.fn();
  const scene = { ...scene3d(), name: 'gust' };
  const part = new SequenceExportSection(
    document,
    new DynamicsClient({ fetch: server.fetch }),
    new ExportsClient({ fetch: server.fetch }),
    () => scene,
    new MessageLine(document, notify),
    { preset: () => placed.preset, bounds: () => placed.bounds, blend: () => placed.blend },
    () => new Promise<void>((resolve) => setTimeout(resolve, 0)),
  );
  document.body.replaceChildren(part.element);
  part.opened();
  return { part, server, notify };
}

describe('SequenceExportSection', () => {
  beforeEach(() => Object.assign(placed, { preset: 'identity', bounds: null, blend: 0 }));

  it("writes the frames in the dialog's axes and bounds, dynamics with the panel's blend", () => {
    const { part } = section({});
    Object.assign(placed, { preset: 'unreal', bounds: { min: [0, 0, 0], max: [2, 1, 1] } });
    placed.blend = 0.25;
    const motion = found<HTMLSelectElement>(part.element, '[name="sequence-motion"]');
    expect(part.request()).toMatchObject({ preset: 'unreal', bounds: placed.bounds });
    expect(part.request()).not.toHaveProperty('blend'); // keyframes have no dynamics
    motion.value = 'dynamics';
    expect(part.request()).toMatchObject({ motion: 'dynamics', blend: 0.25, preset: 'unreal' });
    placed.bounds = null;
    expect(part.request()).not.toHaveProperty('bounds'); // the scene's
  });

  it('starts the job with the frames asked for, follows it and downloads the zip', async () => {
    const done = job({
      status: 'done', progress: 1, elapsedSeconds: 3, filename: 'gust-sequence.zip',
      resultUrl: '/api/jobs/s1/result', report: { format: 'npz', frames: 5 },
    });  // prettier-ignore
    const { part, server } = section({
      'POST /api/sequences': () => json(202, job({ status: 'queued' })),
      'GET /api/jobs/s1': () => json(200, done),
    });
    const set = (name: string, value: string) => {
      const input = found<HTMLInputElement>(part.element, `[name="${name}"]`);
      input.value = value;
    };
    set('sequence-first', '3');
    set('sequence-last', '7');
    set('sequence-cells', '16');
    found<HTMLSelectElement>(part.element, '[name="sequence-motion"]').value = 'dynamics';
    const summary = found(part.element, '[data-testid="sequence-summary"]');
    expect(summary.textContent).toContain('no keys');
    byText<HTMLButtonElement>(part.element, 'button', 'Export sequence (background job)').click();
    await vi.waitFor(() =>
      expect(downloads).toEqual([{ href: '/api/jobs/s1/result', download: 'gust-sequence.zip' }]),
    );
    expect(server.calls[0].body).toMatchObject({
      format: 'npz', resolution: [16, 16, 16], first: 3, last: 7, motion: 'dynamics',
      packaging: 'zip',
    });  // prettier-ignore
    expect(found(part.element, '[data-testid="sequence-report"]').textContent).toBe(
      '5 frames in gust-sequence.zip',
    );
  });

  it('cancels a running sequence and downloads nothing', async () => {
    let cancelled = false;
    const { part, server } = section({
      'POST /api/sequences': () => json(202, job({ status: 'queued' })),
      'GET /api/jobs/s1': () =>
        json(200, cancelled ? job({ status: 'cancelled', progress: 0.4 }) : job({ progress: 0.4 })),
      'DELETE /api/jobs/s1': () => {
        cancelled = true;
        return json(200, job({ progress: 0.4, cancelRequested: true }));
      },
    });
    byText<HTMLButtonElement>(part.element, 'button', 'Export sequence (background job)').click();
    const text = found(part.element, '[data-testid="sequence-progress-text"]');
    await vi.waitFor(() => expect(text.textContent).toContain('40%'));
    byText<HTMLButtonElement>(part.element, 'button', 'Cancel sequence').click();
    await vi.waitFor(() => expect(text.textContent).toBe('Cancelled at 40%'));
    expect(server.calls.some((c) => c.method === 'DELETE')).toBe(true);
    expect(downloads).toEqual([]);
    part.dispose();
  });
});
