import { describe, expect, it } from 'vitest';
import { dispositionFilename, ExportsClient, type Job } from '../../src/api/exportsClient';
import { fakeServer, json, scene3d } from '../dialogs/fixtures';

const job = (over: Partial<Job> = {}): Job => ({
  id: '1-ab',
  kind: 'export-npz',
  status: 'running',
  progress: 0.42,
  etaSeconds: 12.4,
  elapsedSeconds: 3,
  report: null,
  error: null,
  filename: null,
  cancelRequested: false,
  resultUrl: null,
  ...over,
});

describe('ExportsClient', () => {
  it('returns the file and the report header of a direct export', async () => {
    const report = {
      format: 'fga',
      fdMaxAbsDiv: 0.18,
      fdMeanAbsDiv: 0.05,
      analyticMaxAbsDiv: 1e-16,
      warnings: [],
    };
    const server = fakeServer({
      'POST /api/exports': () =>
        new Response('8,4,6,\n', {
          status: 200,
          headers: {
            'Content-Disposition': 'attachment; filename="t-unreal.fga"',
            'X-Jetfield-Report': JSON.stringify(report),
          },
        }),
    });
    const outcome = await new ExportsClient({ fetch: server.fetch }).start({
      scene: scene3d(),
      format: 'fga',
      resolution: [8, 6, 4],
      preset: 'unreal',
    });
    expect(server.calls[0].body).toEqual({
      scene: scene3d(),
      format: 'fga',
      resolution: [8, 6, 4],
      preset: 'unreal',
    });
    expect(outcome.kind).toBe('file');
    if (outcome.kind !== 'file') return;
    expect(outcome.filename).toBe('t-unreal.fga');
    expect(outcome.report).toEqual(report);
    expect(await outcome.blob.text()).toBe('8,4,6,\n');
  });

  it('returns the job of a 202 answer, polls it, cancels it', async () => {
    const server = fakeServer({
      'POST /api/exports': () =>
        json(202, job({ status: 'queued', progress: 0, etaSeconds: null })),
      'GET /api/jobs/1-ab': () => json(200, job()),
      'DELETE /api/jobs/1-ab': () => json(200, job({ cancelRequested: true })),
    });
    const client = new ExportsClient({ fetch: server.fetch });
    const outcome = await client.start({
      scene: scene3d(),
      format: 'npz',
      resolution: [100, 100, 100],
    });
    expect(outcome).toEqual({
      kind: 'job',
      job: job({ status: 'queued', progress: 0, etaSeconds: null }),
    });
    expect((await client.job('1-ab')).progress).toBe(0.42);
    expect((await client.cancel('1-ab')).cancelRequested).toBe(true);
    expect(server.calls.map((c) => c.method)).toEqual(['POST', 'GET', 'DELETE']);
    expect(client.resultUrl('1-ab')).toBe('/api/jobs/1-ab/result');
  });

  it('refuses unknown job states and reads formats', async () => {
    const bad = fakeServer({
      'GET /api/jobs/x': () => json(200, job({ status: 'weird' as Job['status'] })),
    });
    await expect(new ExportsClient({ fetch: bad.fetch }).job('x')).rejects.toThrow(
      'unknown job status "weird"',
    );
    const missing = fakeServer({
      'GET /api/exports/formats': () => json(200, { formats: [], presets: [] }),
    });
    await expect(new ExportsClient({ fetch: missing.fetch }).formats()).rejects.toThrow(
      'formats.vdb is not object',
    );
  });

  it('parses Content-Disposition file names', () => {
    expect(dispositionFilename('attachment; filename="a b.vdb"')).toBe('a b.vdb');
    expect(dispositionFilename("attachment; filename*=UTF-8''f%C3%BC.npz")).toBe('fü.npz');
    expect(dispositionFilename('attachment')).toBeNull();
    expect(dispositionFilename(null)).toBeNull();
  });
});
