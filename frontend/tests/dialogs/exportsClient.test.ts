import { describe, expect, it } from 'vitest';
import { dispositionFilename, ExportsClient, type Job } from '../../src/dialogs/exportsClient';
import { formatDuration, progressText, watchJob } from '../../src/dialogs/jobWatcher';
import { fakeServer, json, scene3d } from './fixtures';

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

describe('watchJob', () => {
  it('polls until the job is final and reports every snapshot', async () => {
    const states = [
      job({ progress: 0.5 }),
      job({ progress: 0.9, etaSeconds: 1 }),
      job({ status: 'done', progress: 1, etaSeconds: 0, filename: 'f.npz' }),
    ];
    const seen: number[] = [];
    const waits: number[] = [];
    const final = await watchJob(
      { job: async () => states.shift()! },
      job({ status: 'queued', progress: 0 }),
      {
        onUpdate: (j) => seen.push(j.progress),
        sleep: async (ms) => void waits.push(ms),
        intervalMs: 250,
      },
    );
    expect(final.status).toBe('done');
    expect(seen).toEqual([0, 0.5, 0.9, 1]);
    expect(waits).toEqual([250, 250, 250]);
  });

  it('stops polling when aborted', async () => {
    const stop = new AbortController();
    let polls = 0;
    const last = await watchJob({ job: async () => ((polls += 1), job()) }, job(), {
      onUpdate: () => undefined,
      sleep: async () => {
        if (polls === 2) stop.abort();
      },
      signal: stop.signal,
    });
    expect(polls).toBe(2);
    expect(last.status).toBe('running');
  });

  it('writes progress lines with percentage and ETA', () => {
    expect(progressText(job())).toBe('Running: 42% — about 12 s left');
    expect(progressText(job({ etaSeconds: null }))).toBe('Running: 42% — estimating time left');
    expect(progressText(job({ etaSeconds: 75 }))).toBe('Running: 42% — about 1 min 15 s left');
    expect(progressText(job({ cancelRequested: true }))).toBe('Cancelling at 42%…');
    expect(progressText(job({ status: 'cancelled' }))).toBe('Cancelled at 42%');
    expect(progressText(job({ status: 'failed', error: 'disk full' }))).toBe('Failed: disk full');
    expect(progressText(job({ status: 'done', elapsedSeconds: 3.2 }))).toBe('Done in 3 s');
    expect(formatDuration(0.2)).toBe('< 1 s');
  });
});
