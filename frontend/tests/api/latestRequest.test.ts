import { describe, expect, it } from 'vitest';
import { ApiError } from '../../src/api/errors';
import { LatestRequest } from '../../src/api/latestRequest';

interface Pending {
  input: string;
  signal: AbortSignal;
  resolve: (value: string) => void;
  reject: (error: unknown) => void;
}

function controllable() {
  const pending: Pending[] = [];
  const latest = new LatestRequest<string, string>(
    (input, signal) =>
      new Promise((resolve, reject) => pending.push({ input, signal, resolve, reject })),
  );
  const seen: string[] = [];
  latest.events.on('pending', ({ revision }) => seen.push(`pending ${revision}`));
  latest.events.on('result', ({ revision, value }) => seen.push(`result ${revision} ${value}`));
  latest.events.on('error', ({ revision, error }) =>
    seen.push(`error ${revision} ${error.message}`),
  );
  return { latest, pending, seen };
}

describe('LatestRequest', () => {
  it('drops the result of a superseded revision and aborts its request', async () => {
    const { latest, pending, seen } = controllable();
    const first = latest.request('a', 1);
    const second = latest.request('b', 2);
    expect(pending[0].signal.aborted).toBe(true);
    expect(pending[1].signal.aborted).toBe(false);
    pending[1].resolve('B');
    pending[0].resolve('A');
    await Promise.all([first, second]);
    expect(seen).toEqual(['pending 1', 'pending 2', 'result 2 B']);
  });

  it('ignores a request for a revision older than the newest', async () => {
    const { latest, pending, seen } = controllable();
    void latest.request('b', 5);
    await latest.request('a', 4);
    expect(pending.map((p) => p.input)).toEqual(['b']);
    expect(seen).toEqual(['pending 5']);
  });

  it('reports errors of the newest revision only, wrapping non-API errors', async () => {
    const { latest, pending, seen } = controllable();
    const first = latest.request('a', 1);
    pending[0].reject(new ApiError(422, 'bad sigma', '/scene/particles/0/sigma'));
    await first;
    const second = latest.request('b', 2);
    const third = latest.request('c', 3);
    pending[1].reject(new Error('stale failure'));
    pending[2].reject(new Error('plain failure'));
    await Promise.all([second, third]);
    expect(seen).toEqual([
      'pending 1',
      'error 1 bad sigma',
      'pending 2',
      'pending 3',
      'error 3 plain failure',
    ]);
  });

  it('swallows aborts and lets skip() invalidate a request in flight', async () => {
    const { latest, pending, seen } = controllable();
    const first = latest.request('a', 1);
    latest.skip(2);
    expect(pending[0].signal.aborted).toBe(true);
    pending[0].reject(new DOMException('aborted', 'AbortError'));
    await first;
    expect(seen).toEqual(['pending 1']);
    expect(latest.revision).toBe(2);
  });
});
