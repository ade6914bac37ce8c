import { describe, expect, it } from 'vitest';
import { ApiError } from '../../src/api/errors';
import { PresetsClient } from '../../src/api/presetsClient';
import { fakeServer, json, VECTOR_SCENE } from '../dialogs/fixtures';

const summary = {
  id: 'abc_DEF-123',
  name: 'Tornado',
  description: 'd',
  author: 'Ana',
  tags: ['wind'],
  createdAt: '2026-12-14T05:42:34Z',
  updatedAt: '2026-12-14T05:42:34Z',
  currentVersion: 2,
  shareUrl: '/p/abc_DEF-123',
  thumbnailUrl: null,
};
const preset = (version: number) => ({
  ...summary,
  version: {
    version,
    schemaVersion: 1,
    createdAt: summary.createdAt,
    shareUrl: `/p/abc_DEF-123?v=${version}`,
    thumbnailUrl: null,
    scene: VECTOR_SCENE,
    migratedFrom: null,
  },
});

async function rejection(promise: Promise<unknown>): Promise<ApiError> {
  try {
    await promise;
  } catch (error) {
    expect(error).toBeInstanceOf(ApiError);
    return error as ApiError;
  }
  throw new Error('expected the call to fail');
}

describe('PresetsClient', () => {
  it(
    'lists with search, tag, sort and order as query parameters, leaving empty ones ' + 'out',
    async () => {
      const server = fakeServer({
        'GET /api/presets': () => json(200, { items: [summary], total: 1, limit: 20, offset: 0 }),
      });
      const client = new PresetsClient({ fetch: server.fetch, baseUrl: 'http://h:1/' });
      const page = await client.list({
        q: 'tor nado',
        tag: 'wind',
        sort: 'created',
        order: 'asc',
        offset: undefined,
      });
      expect(page.items).toEqual([summary]);
      const url = new URL(server.calls[0].url);
      expect(url.origin + url.pathname).toBe('http://h:1/api/presets');
      expect(Object.fromEntries(url.searchParams)).toEqual({
        q: 'tor nado',
        tag: 'wind',
        sort: 'created',
        order: 'asc',
      });
      await client.list({ q: '' });
      expect(server.calls[1].url).toBe('http://h:1/api/presets');
    },
  );

  it('opens the latest version or a given one', async () => {
    const server = fakeServer({
      'GET /api/presets/abc_DEF-123': () => json(200, preset(2)),
      'GET /api/presets/abc_DEF-123/versions/1': () => json(200, preset(1)),
    });
    const client = new PresetsClient({ fetch: server.fetch });
    expect((await client.get('abc_DEF-123')).version.version).toBe(2);
    expect((await client.get('abc_DEF-123', 1)).version.version).toBe(1);
  });

  it(
    'sends create, rename, duplicate, delete and new-version requests with their ' + 'bodies',
    async () => {
      const server = fakeServer({
        'POST /api/presets': () => json(201, preset(1)),
        'PATCH /api/presets/abc_DEF-123': (call) =>
          json(200, { ...summary, ...(call.body as object) }),
        'POST /api/presets/abc_DEF-123/duplicate': () =>
          json(201, { ...preset(1), id: 'copy', name: 'Tornado (copy)' }),
        'DELETE /api/presets/abc_DEF-123': () => new Response(null, { status: 204 }),
        'POST /api/presets/abc_DEF-123/versions': () => json(201, preset(3)),
        'GET /api/presets/abc_DEF-123/versions': () =>
          json(200, {
            items: [preset(1).version, preset(2).version].map(
              ({ scene: _s, migratedFrom: _m, ...v }) => v,
            ),
          }),
      });
      const client = new PresetsClient({ fetch: server.fetch });
      await client.create({
        name: 'Tornado',
        tags: ['wind'],
        scene: VECTOR_SCENE,
        thumbnail: 'data:image/png;base64,AA',
      });
      expect(server.calls[0]).toMatchObject({
        method: 'POST',
        body: {
          name: 'Tornado',
          tags: ['wind'],
          scene: VECTOR_SCENE,
          thumbnail: 'data:image/png;base64,AA',
        },
      });
      expect((await client.update('abc_DEF-123', { name: 'Renamed' })).name).toBe('Renamed');
      expect(server.calls[1].body).toEqual({ name: 'Renamed' });
      expect((await client.duplicate('abc_DEF-123')).id).toBe('copy');
      expect(server.calls[2].body).toEqual({});
      await client.remove('abc_DEF-123');
      expect(server.calls[3].method).toBe('DELETE');
      expect((await client.addVersion('abc_DEF-123', VECTOR_SCENE, null)).version.version).toBe(3);
      expect(server.calls[4].body).toEqual({ scene: VECTOR_SCENE, thumbnail: null });
      expect((await client.versions('abc_DEF-123')).map((v) => v.version)).toEqual([1, 2]);
    },
  );

  it('encodes ids in paths', async () => {
    const server = fakeServer({});
    const client = new PresetsClient({ fetch: server.fetch });
    await rejection(client.get('../x?y'));
    expect(server.calls[0].url).toBe('/api/presets/..%2Fx%3Fy');
  });

  it('turns error bodies into ApiErrors with the server message and pointer', async () => {
    const server = fakeServer({
      'POST /api/presets': () =>
        json(422, { detail: { path: '/scene/dim', message: 'missing required property "dim"' } }),
    });
    const error = await rejection(
      new PresetsClient({ fetch: server.fetch }).create({ name: 'x', scene: VECTOR_SCENE }),
    );
    expect(error.status).toBe(422);
    expect(error.describe()).toBe(
      'server error 422: missing required property "dim" (at /scene/dim)',
    );
    const down = await rejection(
      new PresetsClient({ fetch: () => Promise.reject(new TypeError('Failed to fetch')) }).list(),
    );
    expect(down.describe()).toBe('cannot reach the server (Failed to fetch)');
  });

  it('refuses malformed answers naming the field', async () => {
    const server = fakeServer({ 'GET /api/presets/x': () => json(200, { ...preset(1), name: 5 }) });
    const error = await rejection(new PresetsClient({ fetch: server.fetch }).get('x'));
    expect(error.message).toBe('malformed response from the server: preset.name is not string');
    const noScene = fakeServer({
      'GET /api/presets/x': () =>
        json(200, { ...preset(1), version: { ...preset(1).version, scene: null } }),
    });
    expect(
      (await rejection(new PresetsClient({ fetch: noScene.fetch }).get('x'))).message,
    ).toContain('preset.version.scene');
  });

  it('reads the gallery and one gallery scene', async () => {
    const item = {
      slug: 'tornado',
      name: 'Tornado',
      description: 'd',
      dim: 3,
      tags: ['3d'],
      sceneUrl: '/api/gallery/tornado',
      thumbnailUrl: '/api/gallery/tornado/thumbnail.png?v=1',
    };
    const server = fakeServer({
      'GET /api/gallery': () => json(200, { items: [item] }),
      'GET /api/gallery/tornado': () => json(200, { ...item, scene: VECTOR_SCENE }),
    });
    const client = new PresetsClient({ fetch: server.fetch });
    expect(await client.gallery()).toEqual([item]);
    expect((await client.galleryScene('tornado')).scene).toEqual(VECTOR_SCENE);
  });
});
