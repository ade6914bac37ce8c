import { describe, expect, it } from 'vitest';
import type { Job } from '../../../src/api/exportsClient';
import { formatDuration, progressText, watchJob } from '../../../src/dialogs/jobs/jobWatcher';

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
