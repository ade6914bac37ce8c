import { describe, expect, it } from 'vitest';
import type { Job } from '../../../src/api/exportsClient';
import { EtaSmoother } from '../../../src/dialogs/project/etaSmoother';

const job = (elapsed: number, progress: number, eta: number | null): Job => ({
  id: 'j1',
  kind: 'projection',
  status: 'running',
  progress,
  etaSeconds: eta,
  elapsedSeconds: elapsed,
  report: null,
  error: null,
  filename: null,
  cancelRequested: false,
  resultUrl: null,
});

describe('EtaSmoother', () => {
  it('counts down steadily where the server jumps 8 -> 16 -> 8 s', () => {
    const smoother = new EtaSmoother();
    // a job at a steady 4 % a second; the server's estimate jumps with the fit's stages
    const server = [30, 20, 8, 16, 8, 16, 8, 4];
    const shown = server.map(
      (eta, k) => smoother.smooth(job(k + 1, 0.04 * (k + 1), eta)).etaSeconds,
    );
    const steps = shown.slice(1).map((eta, k) => shown[k]! - eta!);
    // every poll, a second later: the time left falls by about a second, never rises
    for (const step of steps) {
      expect(step).toBeGreaterThan(0.5);
      expect(step).toBeLessThan(1.5);
    }
    expect(shown[shown.length - 1]).toBeCloseTo((8 * 0.68) / 0.32, 6);
  });

  it('uses the server estimate at the very start and leaves final jobs alone', () => {
    const smoother = new EtaSmoother();
    expect(smoother.smooth(job(0.1, 0.001, 30)).etaSeconds).toBe(30);
    const done = { ...job(5, 1, null), status: 'done' as const };
    expect(smoother.smooth(done)).toBe(done);
    expect(smoother.smooth(job(0, 0, null)).etaSeconds).toBeNull();
  });
});
