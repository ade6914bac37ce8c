import { describe, expect, it } from 'vitest';
import { ApiClient, type FetchLike } from '../../src/api/client';
import { ApiError } from '../../src/api/errors';
import { createScene, withParticles, zeroJet } from '../../src/model/scene';

const scene = withParticles(createScene({ bounds: { min: [-1, -1], max: [1, 1] } }), [
  zeroJet([0, 0], 0.3, [1, 0]),
]);

function json(status: number, body: unknown): Response {
  return new Response(JSON.stringify(body), {
    status,
    headers: { 'Content-Type': 'application/json' },
  });
}

function recordingFetch(response: () => Response | Promise<Response>) {
  const calls: Array<{ url: string; init?: RequestInit }> = [];
  const fetch: FetchLike = async (url, init) => {
    calls.push({ url, init });
    return response();
  };
  return { calls, fetch };
}

async function rejection(promise: Promise<unknown>): Promise<ApiError> {
  try {
    await promise;
  } catch (error) {
    expect(error).toBeInstanceOf(ApiError);
    return error as ApiError;
  }
  throw new Error('expected the call to fail');
}

describe('ApiClient.streamlines', () => {
  const good = {
    lines: [
      {
        points: [
          [0, 0],
          [0.1, 0],
        ],
        speeds: [1, 0.9],
      },
    ],
    warnings: ['w'],
    solve: null,
  };

  it('POSTs {scene, maxLines, seed} as JSON to /api/streamlines under the base URL', async () => {
    const { calls, fetch } = recordingFetch(() => json(200, good));
    const client = new ApiClient({ baseUrl: 'http://host:1/', fetch });
    const result = await client.streamlines(scene, { maxLines: 7, seed: 3 });
    expect(result).toEqual(good);
    expect(calls).toHaveLength(1);
    expect(calls[0].url).toBe('http://host:1/api/streamlines');
    expect(calls[0].init?.method).toBe('POST');
    expect(new Headers(calls[0].init?.headers).get('content-type')).toBe('application/json');
    expect(JSON.parse(String(calls[0].init?.body))).toEqual({ scene, maxLines: 7, seed: 3 });
  });

  it('turns a 422 {detail: {path, message}} into an ApiError with both', async () => {
    const { fetch } = recordingFetch(() =>
      json(422, { detail: { path: '/scene/particles/0/sigma', message: 'sigma must be > 0' } }),
    );
    const error = await rejection(new ApiClient({ fetch }).streamlines(scene));
    expect(error.status).toBe(422);
    expect(error.path).toBe('/scene/particles/0/sigma');
    expect(error.message).toBe('sigma must be > 0');
    expect(error.describe()).toBe(
      'server error 422: sigma must be > 0 (at /scene/particles/0/sigma)',
    );
  });

  it('reports a non-JSON 500 by its status text and a string detail as is', async () => {
    const plain = recordingFetch(
      () => new Response('boom', { status: 500, statusText: 'Internal Server Error' }),
    );
    const e1 = await rejection(new ApiClient({ fetch: plain.fetch }).streamlines(scene));
    expect([e1.status, e1.message]).toEqual([500, 'Internal Server Error']);
    const str = recordingFetch(() => json(404, { detail: 'Not Found' }));
    const e2 = await rejection(new ApiClient({ fetch: str.fetch }).streamlines(scene));
    expect([e2.status, e2.message, e2.path]).toEqual([404, 'Not Found', '']);
  });

  it('reports an unreachable server as status 0', async () => {
    const fetch: FetchLike = async () => {
      throw new TypeError('Failed to fetch');
    };
    const error = await rejection(new ApiClient({ fetch }).streamlines(scene));
    expect(error.status).toBe(0);
    expect(error.describe()).toBe('cannot reach the server (Failed to fetch)');
  });

  it.each([
    [{ lines: 'x', warnings: [] }, /lines is not an array/],
    [
      { lines: [{ points: [[0, 0]], speeds: [] }], warnings: [] },
      /lines\[0\]\.speeds must be 1 finite numbers/,
    ],
    [
      { lines: [{ points: [[0, 0, 0]], speeds: [1] }], warnings: [] },
      /lines\[0\]\.points\[0\] must be 2 finite numbers/,
    ],
    [{ lines: [], warnings: [1] }, /warnings/],
  ])('rejects a malformed answer %j', async (body, message) => {
    const { fetch } = recordingFetch(() => json(200, body));
    const error = await rejection(new ApiClient({ fetch }).streamlines(scene));
    expect(error.message).toMatch(message);
  });

  it('rethrows an abort unchanged so callers can ignore it', async () => {
    const fetch: FetchLike = async () => {
      throw new DOMException('aborted', 'AbortError');
    };
    await expect(new ApiClient({ fetch }).streamlines(scene)).rejects.toMatchObject({
      name: 'AbortError',
    });
  });
});

describe('ApiClient.health', () => {
  it('accepts {status: "ok"} and rejects anything else', async () => {
    const ok = recordingFetch(() => json(200, { status: 'ok' }));
    await expect(new ApiClient({ fetch: ok.fetch }).health()).resolves.toEqual({ status: 'ok' });
    expect(ok.calls[0].url).toBe('/api/health');
    const bad = recordingFetch(() => json(200, { status: 'degraded' }));
    await expect(new ApiClient({ fetch: bad.fetch }).health()).rejects.toThrow(/not healthy/);
  });
});
