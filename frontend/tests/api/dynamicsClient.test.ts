import { describe, expect, it } from 'vitest';
import { DynamicsClient } from '../../src/api/dynamicsClient';
import { ApiError } from '../../src/api/errors';
import { fakeServer, json, scene3d } from '../dialogs/fixtures';

const RUN = {
  t: [0, 1],
  q: [[[0, 0, 0]], [[1, 0, 0]]],
  p: [[[1, 0, 0]], [[1, 0, 0]]],
  mu: [[[[0, 0, 0], [0, 0, 0], [0, 0, 0]]], [[[0, 0, 0], [0, 0, 0], [0, 0, 0]]]],
  energy: [0.5, 0.5],
  sigma: 1,
  a: 1,
  blend: 0,
  energySummary: { start: 0.5, end: 0.5, relativeDrift: 0 },
  warnings: [],
};

describe('DynamicsClient', () => {
  it('posts a run and returns its frames', async () => {
    const server = fakeServer({ 'POST /api/dynamics': () => json(200, RUN) });
    const run = await new DynamicsClient({ fetch: server.fetch }).run({
      scene: scene3d(),
      duration: 1,
      steps: 1,
      blend: 0.25,
    });
    expect(run.q[1]).toEqual([[1, 0, 0]]);
    expect(server.calls[0].body).toMatchObject({ duration: 1, steps: 1, blend: 0.25 });
  });

  it('passes the refusal that names the field', async () => {
    const detail = { path: '/steps', message: 'use at most 9 steps' };
    const server = fakeServer({ 'POST /api/dynamics': () => json(422, { detail }) });
    const client = new DynamicsClient({ fetch: server.fetch });
    const error = await client.run({ scene: scene3d(), duration: 1, steps: 99 }).catch((e) => e);
    expect(error).toBeInstanceOf(ApiError);
    expect((error as ApiError).path).toBe('/steps');
    expect((error as ApiError).describe()).toContain('use at most 9 steps (at /steps)');
  });

  it('refuses frames of different lengths', async () => {
    const server = fakeServer({ 'POST /api/dynamics': () => json(200, { ...RUN, energy: [1] }) });
    const client = new DynamicsClient({ fetch: server.fetch });
    await expect(client.run({ scene: scene3d(), duration: 1, steps: 1 })).rejects.toThrow(
      'different lengths',
    );
  });

  it('starts a sequence job', async () => {
    const job = {
      id: '1-a', kind: 'sequence-npz', status: 'queued', progress: 0, etaSeconds: null,
      elapsedSeconds: 0, report: null, error: null, filename: null, cancelRequested: false,
      resultUrl: '/api/jobs/1-a/result',
    };  // prettier-ignore
    const server = fakeServer({ 'POST /api/sequences': () => json(202, job) });
    const started = await new DynamicsClient({ fetch: server.fetch }).startSequence({
      scene: scene3d(),
      format: 'npz',
      resolution: [4, 4, 4],
      first: 1,
      last: 3,
    });
    expect(started.id).toBe('1-a');
    expect(server.calls[0].body).toMatchObject({ format: 'npz', first: 1, last: 3 });
  });
});
