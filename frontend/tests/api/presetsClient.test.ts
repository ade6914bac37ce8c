import { describe, expect, it } from 'vitest';
import { ApiError } from '../../src/api/errors';
import { PresetsClient } from '../../src/api/presetsClient';
import { EditTokens, type StorageLike } from '../../src/api/presetsTokens';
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
  published: false,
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

const TOKEN = 'T0kenOfTheOwner_of-abc_DEF-123-xxxxxxxxxxxx';
const COPY_TOKEN = 'T0kenOfTheCopy_yyyyyyyyyyyyyyyyyyyyyyyyyyyy';

/** A Map-backed localStorage. */
function memoryStorage(): StorageLike & { readonly map: Map<string, string> } {
  const map = new Map<string, string>();
  return {
    map,
    getItem: (key) => map.get(key) ?? null,
    setItem: (key, value) => void map.set(key, value),
    removeItem: (key) => void map.delete(key),
  };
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

  describe('edit tokens', () => {
    it('keeps the token a save answers, out of the preset it returns', async () => {
      const server = fakeServer({
        'POST /api/presets': () => json(201, { ...preset(1), editToken: TOKEN }),
      });
      const storage = memoryStorage();
      const client = new PresetsClient({ fetch: server.fetch, tokens: new EditTokens(storage) });
      const made = await client.create({ name: 'Tornado', scene: VECTOR_SCENE, published: true });
      expect(made).not.toHaveProperty('editToken');
      expect(server.calls[0].body).toMatchObject({ published: true });
      expect(server.calls[0].authorization).toBeNull();
      expect(client.canEdit('abc_DEF-123')).toBe(true);
      // it outlives the client: a new page over the same storage can still edit
      expect(new EditTokens(storage).get('abc_DEF-123')).toBe(TOKEN);
    });

    it('sends the token with every change of that preset and no other request', async () => {
      const server = fakeServer({
        'GET /api/presets/abc_DEF-123': () => json(200, preset(2)),
        'PATCH /api/presets/abc_DEF-123': () => json(200, summary),
        'PUT /api/presets/abc_DEF-123/published': () => json(200, { ...summary, published: true }),
        'POST /api/presets/abc_DEF-123/versions': () => json(201, preset(3)),
        'POST /api/presets/abc_DEF-123/duplicate': () =>
          json(201, { ...preset(1), id: 'copy', editToken: COPY_TOKEN }),
        'DELETE /api/presets/abc_DEF-123': () => new Response(null, { status: 204 }),
      });
      const tokens = new EditTokens(memoryStorage());
      tokens.set('abc_DEF-123', TOKEN);
      const client = new PresetsClient({ fetch: server.fetch, tokens });
      await client.get('abc_DEF-123');
      await client.update('abc_DEF-123', { name: 'x' });
      expect((await client.setPublished('abc_DEF-123', true)).published).toBe(true);
      await client.addVersion('abc_DEF-123', VECTOR_SCENE);
      await client.duplicate('abc_DEF-123');
      await client.remove('abc_DEF-123');
      expect(server.calls.map((c) => [c.method, c.authorization])).toEqual([
        ['GET', null],
        ['PATCH', `Bearer ${TOKEN}`],
        ['PUT', `Bearer ${TOKEN}`],
        ['POST', `Bearer ${TOKEN}`],
        ['POST', null], // duplicating is open to anyone
        ['DELETE', `Bearer ${TOKEN}`],
      ]);
      expect(server.calls[2].body).toEqual({ published: true });
      expect(tokens.get('abc_DEF-123')).toBeNull(); // deleted: forgotten
      expect(tokens.get('copy')).toBe(COPY_TOKEN); // the copy is this browser's
      expect(server.calls.every((c) => !c.url.includes(TOKEN))).toBe(true);
    });

    it('without a token sends the change as is, and the server says what is missing', async () => {
      const server = fakeServer({
        'PATCH /api/presets/abc_DEF-123': () =>
          json(401, { detail: { path: '', message: 'changing a preset needs its edit token' } }),
      });
      const client = new PresetsClient({
        fetch: server.fetch,
        tokens: new EditTokens(memoryStorage()),
      });
      expect(client.canEdit('abc_DEF-123')).toBe(false);
      const error = await rejection(client.update('abc_DEF-123', { name: 'x' }));
      expect(error.describe()).toBe('server error 401: changing a preset needs its edit token');
      expect(server.calls[0].authorization).toBeNull();
    });

    it('lists owned presets by posting the tokens, and forgets those that open none', async () => {
      const server = fakeServer({
        'POST /api/presets/owned': () =>
          json(200, { items: [summary], total: 1, limit: 100, offset: 0, unmatched: ['gone'] }),
      });
      const tokens = new EditTokens(memoryStorage());
      const client = new PresetsClient({ fetch: server.fetch, tokens });
      const none = await client.owned({ limit: 100 });
      expect(none).toEqual({ items: [], total: 0, limit: 100, offset: 0 });
      expect(server.calls).toHaveLength(0); // nothing to show: no request
      tokens.set('abc_DEF-123', TOKEN);
      tokens.set('gone', COPY_TOKEN);
      const page = await client.owned({ q: 'tor', limit: 100 });
      expect(page.items).toEqual([summary]);
      const url = new URL(server.calls[0].url, 'http://h');
      expect(url.pathname).toBe('/api/presets/owned');
      expect(Object.fromEntries(url.searchParams)).toEqual({ q: 'tor', limit: '100' });
      expect(server.calls[0].body).toEqual({
        tokens: { 'abc_DEF-123': TOKEN, gone: COPY_TOKEN },
      });
      expect(tokens.all()).toEqual({ 'abc_DEF-123': TOKEN });
    });

    it('forgets the token of a preset that is already gone when deleting it', async () => {
      const server = fakeServer({});
      const tokens = new EditTokens(memoryStorage());
      tokens.set('gone', TOKEN);
      const client = new PresetsClient({ fetch: server.fetch, tokens });
      expect((await rejection(client.remove('gone'))).status).toBe(404);
      expect(tokens.has('gone')).toBe(false);
    });
  });
});
