// @vitest-environment jsdom
import { afterEach, describe, expect, it, vi } from 'vitest';
import { EditTokens } from '../../../src/api/presetsTokens';
import { json, VECTOR_SCENE } from '../fixtures';
import { byText, dialog, found, mount } from '../harness';

const T = '2026-12-14T05:42:34Z';
const TOKEN = 'Edit-token-of-the-owner_0123456789abcdefghij';
const COPY_TOKEN = 'Edit-token-of-the-copy__0123456789abcdefghij';

const summary = (id: string, name: string, over: object = {}) => ({
  id,
  name,
  description: '',
  author: 'Ana',
  tags: [],
  createdAt: T,
  updatedAt: T,
  currentVersion: 1,
  shareUrl: `/p/${id}`,
  thumbnailUrl: null,
  published: false,
  ...over,
});
const preset = (id: string, name: string, version = 1, over: object = {}) => ({
  ...summary(id, name, over),
  currentVersion: version,
  version: {
    version,
    schemaVersion: 1,
    createdAt: T,
    shareUrl: `/p/${id}?v=${version}`,
    thumbnailUrl: null,
    scene: VECTOR_SCENE,
    migratedFrom: null,
  },
});
const page = (items: object[], extra: object = {}) =>
  json(200, { items, total: items.length, limit: 100, offset: 0, ...extra });

const buttons = (row: Element) =>
  Array.from(row.querySelectorAll('.jf-actions button')).map((b) => b.textContent);

afterEach(() => {
  vi.restoreAllMocks();
  localStorage.clear();
  window.history.replaceState(null, '', '/');
});

describe('preset ownership in the dialogs', () => {
  it(
    'lists its own presets under Mine with rename, publish and delete, and the team ' +
      "library's other presets with open, versions and duplicate only",
    async () => {
      const tokens = new EditTokens();
      tokens.set('mine1', TOKEN);
      tokens.set('mine2', COPY_TOKEN);
      const mine1 = summary('mine1', 'Mine published', { published: true });
      const { root, server } = mount(
        {
          'POST /api/presets/owned': () =>
            page([mine1, summary('mine2', 'Mine only')], { unmatched: [] }),
          'GET /api/presets': () => page([mine1, summary('other1', 'Theirs', { published: true })]),
          'PUT /api/presets/mine2/published': () =>
            json(200, summary('mine2', 'Mine only', { published: true })),
        },
        VECTOR_SCENE,
      );
      byText<HTMLButtonElement>(root, 'nav button', 'Presets').click();
      const mine = found(root, '[data-testid="presets-mine"]');
      const team = found(root, '[data-testid="presets-team"]');
      await vi.waitFor(() =>
        expect(mine.querySelectorAll('[data-testid="preset-row"]')).toHaveLength(2),
      );
      const [published, only] = Array.from(mine.querySelectorAll('[data-testid="preset-row"]'));
      expect(buttons(published)).toEqual([
        'Open',
        'Versions',
        'Rename',
        'Duplicate',
        'Unpublish',
        'Delete',
      ]);
      expect(published.querySelector('.jf-meta')!.textContent).toContain('in the team library');
      expect(only.querySelector('.jf-meta')!.textContent).toContain('only you');
      // an own published preset is listed once, under Mine
      const teamRows = Array.from(team.querySelectorAll('[data-testid="preset-row"]'));
      expect(teamRows.map((r) => r.getAttribute('data-id'))).toEqual(['other1']);
      expect(buttons(teamRows[0])).toEqual(['Open', 'Versions', 'Duplicate']);
      const owned = server.calls.find((c) => c.url.startsWith('/api/presets/owned'))!;
      expect(owned.body).toEqual({ tokens: { mine1: TOKEN, mine2: COPY_TOKEN } });
      expect(server.calls.every((c) => !c.url.includes(TOKEN))).toBe(true);

      byText<HTMLButtonElement>(only, 'button', 'Publish').click();
      await vi.waitFor(() => expect(server.calls.some((c) => c.method === 'PUT')).toBe(true));
      const put = server.calls.find((c) => c.method === 'PUT')!;
      expect([put.body, put.authorization]).toEqual([{ published: true }, `Bearer ${COPY_TOKEN}`]);
    },
  );

  it('duplicates a team preset into one this browser can edit', async () => {
    const { root, server } = mount(
      {
        'POST /api/presets/owned': (call) => {
          const ids = Object.keys((call.body as { tokens: object }).tokens);
          return page(ids.map((id) => summary(id, 'Theirs (copy)')), { unmatched: [] });
        },
        'GET /api/presets': () => page([summary('other1', 'Theirs', { published: true })]),
        'POST /api/presets/other1/duplicate': () =>
          json(201, { ...preset('copy1', 'Theirs (copy)'), editToken: COPY_TOKEN }),
      },
      VECTOR_SCENE,
    );
    byText<HTMLButtonElement>(root, 'nav button', 'Presets').click();
    const team = found(root, '[data-testid="presets-team"]');
    const row = await vi.waitFor(() => found(team, '[data-testid="preset-row"]'));
    expect(server.calls.some((c) => c.url.startsWith('/api/presets/owned'))).toBe(false);
    byText<HTMLButtonElement>(row, 'button', 'Duplicate').click();
    const mine = found(root, '[data-testid="presets-mine"]');
    const copy = await vi.waitFor(() => found(mine, '[data-testid="preset-row"]'));
    expect(copy.getAttribute('data-id')).toBe('copy1');
    expect(buttons(copy)).toContain('Delete');
    expect(new EditTokens().get('copy1')).toBe(COPY_TOKEN);
    expect(server.calls.find((c) => c.url.endsWith('/duplicate'))!.authorization).toBeNull();
  });

  it(
    'saves a shared preset opened without its token as a new version of a copy, never ' +
      'overwriting it, and offers no edit link for it',
    async () => {
      const { root, server } = mount(
        {
          'GET /api/presets/shared1': () => json(200, preset('shared1', 'Shared', 3)),
          'POST /api/presets/shared1/duplicate': () =>
            json(201, { ...preset('copy1', 'Shared (copy)'), editToken: COPY_TOKEN }),
          'POST /api/presets/copy1/versions': () => json(201, preset('copy1', 'Shared (copy)', 2)),
        },
        VECTOR_SCENE,
        { location: { pathname: '/p/shared1', search: '', hash: '', origin: 'http://jet.test' } },
      );
      byText<HTMLButtonElement>(root, 'nav button', 'Share').click();
      await vi.waitFor(() => found(root, '[data-testid="share-link"]'));
      expect(root.querySelector('[data-testid="edit-link"]')).toBeNull();
      expect(found(root, '[data-testid="edit-link-missing"]').textContent).toContain(
        'cannot change this preset',
      );

      byText<HTMLButtonElement>(root, 'nav button', 'Save').click();
      const save = dialog(root, 'save-dialog');
      expect(save.querySelector('.jf-hint')!.textContent).toContain('this browser cannot change');
      byText<HTMLButtonElement>(save, 'button', 'Save as new version of a copy').click();
      await vi.waitFor(() => expect(server.calls).toHaveLength(3));
      expect(server.calls.slice(1).map((c) => [c.method, c.url, c.authorization])).toEqual([
        ['POST', '/api/presets/shared1/duplicate', null],
        ['POST', '/api/presets/copy1/versions', `Bearer ${COPY_TOKEN}`],
      ]);
      expect(server.calls[1].body).toEqual({ version: 3, author: 'Ana' });
      await vi.waitFor(() => expect(save.open).toBe(false));

      // the scene is now the copy's version 2, and this browser may hand it on
      byText<HTMLButtonElement>(root, 'nav button', 'Share').click();
      expect(found<HTMLInputElement>(root, '[data-testid="edit-link"]').value).toBe(
        `http://jet.test/p/copy1#edit=${COPY_TOKEN}`,
      );
      byText<HTMLButtonElement>(root, 'nav button', 'Save').click();
      expect(byText<HTMLButtonElement>(save, 'button', 'Save as new version').disabled).toBe(false);
    },
  );

  it('a new version of its own preset keeps the edited description and tags (PATCH)', async () => {
    window.history.replaceState(null, '', `/p/mine1#edit=${TOKEN}`);
    const { root, server, mounted } = mount(
      {
        'GET /api/presets/mine1': () => json(200, preset('mine1', 'Gust', 1, { tags: ['wind'] })),
        'POST /api/presets/mine1/versions': () =>
          json(201, preset('mine1', 'Gust', 2, { tags: ['wind'] })),
        'PATCH /api/presets/mine1': () =>
          json(200, summary('mine1', 'Gust', { description: 'stronger', tags: ['wind', 'v2'] })),
      },
      VECTOR_SCENE,
      { location: window.location },
    );
    await mounted.ready;
    byText<HTMLButtonElement>(root, 'nav button', 'Save').click();
    const save = dialog(root, 'save-dialog');
    found<HTMLTextAreaElement>(save, '[name="description"]').value = 'stronger';
    found<HTMLInputElement>(save, '[name="tags"]').value = 'wind, v2';
    byText<HTMLButtonElement>(save, 'button', 'Save as new version').click();
    await vi.waitFor(() => expect(save.open).toBe(false));
    expect(server.calls.slice(1).map((c) => [c.method, c.url, c.authorization])).toEqual([
      ['POST', '/api/presets/mine1/versions', `Bearer ${TOKEN}`],
      ['PATCH', '/api/presets/mine1', `Bearer ${TOKEN}`],
    ]);
    // only what was edited: the name stays as it was
    expect(server.calls[2].body).toEqual({ description: 'stronger', tags: ['wind', 'v2'] });
  });

  it('opening an edit link keeps its token, clears the fragment, allows versions', async () => {
    window.history.replaceState(null, '', `/p/shared1#edit=${TOKEN}`);
    const writeText = vi.fn(async () => undefined);
    const { root, server, mounted } = mount(
      {
        'GET /api/presets/shared1': () => json(200, preset('shared1', 'Shared')),
        'POST /api/presets/shared1/versions': () => json(201, preset('shared1', 'Shared', 2)),
      },
      VECTOR_SCENE,
      { location: window.location, clipboard: { writeText } },
    );
    await mounted.ready;
    expect([window.location.pathname, window.location.hash]).toEqual(['/p/shared1', '']);
    expect(new EditTokens().get('shared1')).toBe(TOKEN);
    expect(server.calls.map((c) => c.url)).toEqual(['/api/presets/shared1']);

    byText<HTMLButtonElement>(root, 'nav button', 'Share').click();
    byText<HTMLButtonElement>(root, 'button', 'Copy edit link').click();
    await vi.waitFor(() =>
      expect(writeText).toHaveBeenCalledWith(`${window.location.origin}/p/shared1#edit=${TOKEN}`),
    );

    byText<HTMLButtonElement>(root, 'nav button', 'Save').click();
    byText<HTMLButtonElement>(dialog(root, 'save-dialog'), 'button', 'Save as new version').click();
    await vi.waitFor(() => expect(server.calls).toHaveLength(2));
    expect([server.calls[1].url, server.calls[1].authorization]).toEqual([
      '/api/presets/shared1/versions',
      `Bearer ${TOKEN}`,
    ]);
  });
});
