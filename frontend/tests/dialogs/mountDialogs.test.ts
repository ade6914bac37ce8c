// @vitest-environment jsdom
import { afterEach, describe, expect, it, vi } from 'vitest';
import { EditTokens } from '../../src/api/presetsTokens';
import { encodeScenePayload, MESSAGES } from '../../src/dialogs/share/shareUrl';
import { HOSTILE, json, scene3d, VECTOR_SCENE } from './fixtures';
import { byText, dialog, dropFile, found, mount } from './harness';

const T = '2026-12-14T05:42:34Z';
const TOKEN = 'Edit-token-of-the-owner_0123456789abcdefghij';
const summary = (id: string, name: string, over: object = {}) => ({
  id,
  name,
  description: HOSTILE,
  author: HOSTILE,
  tags: ['wind'],
  createdAt: T,
  updatedAt: T,
  currentVersion: 2,
  shareUrl: `/p/${id}`,
  thumbnailUrl: null,
  published: false,
  ...over,
});
const preset = (id: string, name: string, version: number, scene: object = VECTOR_SCENE) => ({
  ...summary(id, name),
  version: {
    version,
    schemaVersion: 1,
    createdAt: T,
    shareUrl: `/p/${id}?v=${version}`,
    thumbnailUrl: null,
    scene,
    migratedFrom: null,
  },
});

/** No element, attribute or handler from the hostile strings made it into the DOM. */
function expectNoInjection(): void {
  expect(document.querySelector('script')).toBeNull();
  expect(document.querySelector('img[src="x"]')).toBeNull();
  expect(document.querySelector('[onerror]')).toBeNull();
}

afterEach(() => {
  vi.restoreAllMocks();
  localStorage.clear(); // the edit tokens the browser kept
});

describe('mountDialogs', () => {
  it('adds the toolbar buttons and the dialogs to the root', () => {
    const { root } = mount({}, VECTOR_SCENE);
    const labels = Array.from(root.querySelectorAll('nav button')).map((b) => b.textContent);
    expect(labels).toEqual([
      'Gallery',
      'Presets',
      'Save',
      'Share',
      'Import',
      'Download .jetfield.json',
      'Export',
      'Project field',
    ]);
    expect(root.querySelectorAll('dialog')).toHaveLength(6);
  });

  it(
    'shows gallery names and descriptions as text and opens the chosen one as one ' +
      'replaceScene',
    async () => {
      const item = {
        slug: 'evil',
        name: HOSTILE,
        description: HOSTILE,
        dim: 2,
        tags: ['2d'],
        sceneUrl: '/api/gallery/evil',
        thumbnailUrl: '/api/gallery/evil/thumbnail.png',
      };
      const { root, ctx, mounted } = mount(
        {
          'GET /api/gallery': () => json(200, { items: [item] }),
          'GET /api/gallery/evil': () => json(200, { ...item, scene: scene3d() }),
        },
        VECTOR_SCENE,
      );
      mounted.openGallery();
      const card = await vi.waitFor(() =>
        found<HTMLButtonElement>(root, '[data-testid="gallery-item"]'),
      );
      expect(card.querySelector('.jf-name')!.textContent).toBe(HOSTILE);
      expect(card.querySelector('.jf-description')!.textContent).toBe(HOSTILE);
      expectNoInjection();
      card.click();
      await vi.waitFor(() => expect(ctx.replaceScene).toHaveBeenCalledTimes(1));
      expect(ctx.replaceScene).toHaveBeenCalledWith(scene3d(), `Open gallery preset "${HOSTILE}"`);
      expect(ctx.setReadOnlyUntilEdited).toHaveBeenCalledWith(null);
      expect(dialog(root, 'gallery-dialog').open).toBe(false);
    },
  );

  it('opens /p/<id>?v=<n> read-only until edited, and then skips the start gallery', async () => {
    const { ctx, mounted, server, root } = mount(
      {
        'GET /api/presets/abcDEF_12-x/versions/1': () =>
          json(200, preset('abcDEF_12-x', 'Shot 12', 1, scene3d())),
      },
      VECTOR_SCENE,
      {
        location: {
          pathname: '/p/abcDEF_12-x',
          search: '?v=1',
          hash: '',
          origin: 'http://jet.test',
        },
      },
    );
    await mounted.ready;
    expect(ctx.replaceScene).toHaveBeenCalledWith(scene3d(), 'Open preset "Shot 12" version 1');
    expect(ctx.setReadOnlyUntilEdited).toHaveBeenCalledWith({
      presetId: 'abcDEF_12-x',
      version: 1,
    });
    mounted.openGallery();
    expect(dialog(root, 'gallery-dialog').open).toBe(false);
    expect(server.calls.map((c) => c.url)).toEqual(['/api/presets/abcDEF_12-x/versions/1']);
    // Share now offers this preset's link
    byText<HTMLButtonElement>(root, 'nav button', 'Share').click();
    expect(root.querySelector<HTMLInputElement>('[data-testid="share-link"]')!.value).toBe(
      'http://jet.test/p/abcDEF_12-x',
    );
    expect(root.querySelector<HTMLInputElement>('[data-testid="share-version-link"]')!.value).toBe(
      'http://jet.test/p/abcDEF_12-x?v=1',
    );
  });

  it('reports a missing shared preset and loads nothing', async () => {
    const { ctx, mounted, root } = mount({}, VECTOR_SCENE, {
      location: { pathname: '/p/gone', search: '', hash: '', origin: 'http://jet.test' },
    });
    await mounted.ready;
    expect(ctx.replaceScene).not.toHaveBeenCalled();
    const message = root.querySelector('[data-testid="dialogs-message"]')!;
    expect(message.getAttribute('role')).toBe('alert');
    expect(message.textContent).toBe(
      'Cannot open the shared preset: server error 404: no route GET /api/presets/gone',
    );
  });

  it('opens a scene carried in #s= and refuses a damaged one with the spec message', async () => {
    const payload = await encodeScenePayload(scene3d());
    const good = mount({}, VECTOR_SCENE, {
      location: { pathname: '/', search: '', hash: `#s=${payload}`, origin: 'http://jet.test' },
    });
    await good.mounted.ready;
    expect(good.ctx.replaceScene).toHaveBeenCalledWith(scene3d(), 'Open scene from link');
    const bad = mount({}, VECTOR_SCENE, {
      location: { pathname: '/', search: '', hash: '#s=1.***', origin: 'http://jet.test' },
    });
    await bad.mounted.ready;
    expect(bad.ctx.replaceScene).not.toHaveBeenCalled();
    expect(bad.ctx.notify).toHaveBeenCalledWith(MESSAGES.notBase64, 'error');
  });

  it(
    'refuses a dropped invalid file with the path of the first error and keeps the open ' + 'scene',
    async () => {
      const { ctx, state, root } = mount({}, VECTOR_SCENE);
      const bad = { ...VECTOR_SCENE, kernel: {} };
      const event = dropFile(document.body, new File([JSON.stringify(bad)], 'bad.jetfield.json'));
      expect(event.defaultPrevented).toBe(true);
      const message = root.querySelector('[data-testid="dialogs-message"]')!;
      await vi.waitFor(() =>
        expect(message.textContent).toBe(
          'bad.jetfield.json was not opened: a is required at /kernel/a',
        ),
      );
      expect(message.getAttribute('data-kind')).toBe('error');
      expect(ctx.replaceScene).not.toHaveBeenCalled();
      expect(state.scene).toBe(VECTOR_SCENE);

      const newer = dropFile(
        document.body,
        new File([JSON.stringify({ ...VECTOR_SCENE, schemaVersion: 9 })], 'new.json'),
      );
      expect(newer.defaultPrevented).toBe(true);
      await vi.waitFor(() =>
        expect(message.textContent).toBe(
          'new.json was not opened: schemaVersion 9 is newer than this Jetfield supports (1)',
        ),
      );

      dropFile(document.body, new File([JSON.stringify(scene3d())], 'ok.jetfield.json'));
      await vi.waitFor(() =>
        expect(ctx.replaceScene).toHaveBeenCalledWith(scene3d(), 'Import ok.jetfield.json'),
      );
    },
  );

  it(
    'saves with the form fields, then offers "save as new version" and the share ' + 'link',
    async () => {
      const created = { ...preset('newid', HOSTILE, 1), editToken: TOKEN };
      const { root, server, ctx } = mount(
        {
          'POST /api/presets': () => json(201, created),
          'POST /api/presets/newid/versions': () => json(201, preset('newid', HOSTILE, 2)),
        },
        VECTOR_SCENE,
      );
      byText<HTMLButtonElement>(root, 'nav button', 'Save').click();
      const save = dialog(root, 'save-dialog');
      expect(save.open).toBe(true);
      expect(byText<HTMLButtonElement>(save, 'button', 'Save as new version').disabled).toBe(true);
      save.querySelector<HTMLInputElement>('input[name="name"]')!.value = HOSTILE;
      save.querySelector<HTMLInputElement>('input[name="tags"]')!.value = 'Wind, shot 12,,';
      save.querySelector<HTMLInputElement>('input[name="author"]')!.value = ' Ana ';
      byText<HTMLButtonElement>(save, 'button', 'Save as new preset').click();
      await vi.waitFor(() => expect(server.calls).toHaveLength(1));
      expect(server.calls[0].body).toEqual({
        name: HOSTILE,
        description: '',
        author: 'Ana',
        tags: ['Wind', 'shot 12'],
        scene: VECTOR_SCENE,
        thumbnail: null,
        published: false,
      });
      expect(ctx.captureThumbnail).toHaveBeenCalled();
      await vi.waitFor(() => expect(save.open).toBe(false));

      byText<HTMLButtonElement>(root, 'nav button', 'Save').click();
      const versionButton = byText<HTMLButtonElement>(save, 'button', 'Save as new version');
      expect(versionButton.disabled).toBe(false);
      versionButton.click();
      await vi.waitFor(() => expect(server.calls).toHaveLength(2));
      expect(server.calls[1].url).toBe('/api/presets/newid/versions');
      expect(server.calls[1].authorization).toBe(`Bearer ${TOKEN}`);
      byText<HTMLButtonElement>(root, 'nav button', 'Share').click();
      expect(
        root.querySelector<HTMLInputElement>('[data-testid="share-version-link"]')!.value,
      ).toBe('http://jet.test/p/newid?v=2');
      expectNoInjection();
    },
  );

  it(
    'lists presets with hostile text as text; renames, arms delete, lists and opens ' + 'versions',
    async () => {
      const item = summary('id1', HOSTILE);
      new EditTokens().set('id1', TOKEN); // saved in this browser before
      const { root, server, ctx } = mount(
        {
          'GET /api/presets': () => json(200, { items: [], total: 0, limit: 100, offset: 0 }),
          'POST /api/presets/owned': () =>
            json(200, { items: [item], total: 1, limit: 100, offset: 0, unmatched: [] }),
          'PATCH /api/presets/id1': (call) => json(200, { ...item, ...(call.body as object) }),
          'DELETE /api/presets/id1': () => new Response(null, { status: 204 }),
          'GET /api/presets/id1/versions': () =>
            json(200, {
              items: [1, 2].map((v) => ({
                version: v,
                schemaVersion: 1,
                createdAt: T,
                shareUrl: `/p/id1?v=${v}`,
                thumbnailUrl: null,
              })),
            }),
          'GET /api/presets/id1/versions/1': () => json(200, preset('id1', HOSTILE, 1)),
        },
        VECTOR_SCENE,
      );
      byText<HTMLButtonElement>(root, 'nav button', 'Presets').click();
      const row = await vi.waitFor(() => found<HTMLElement>(root, '[data-testid="preset-row"]'));
      expect(row.querySelector('[data-testid="preset-name"]')!.textContent).toBe(HOSTILE);
      expect(row.querySelector('.jf-description')!.textContent).toBe(HOSTILE);
      expect(row.querySelector('.jf-meta')!.textContent).toContain(`by ${HOSTILE}`);
      expectNoInjection();

      byText<HTMLButtonElement>(row, 'button', 'Versions').click();
      await vi.waitFor(() =>
        expect(row.querySelectorAll('[data-testid="preset-version"]')).toHaveLength(2),
      );
      byText<HTMLButtonElement>(row, 'button', 'Open version 1').click();
      await vi.waitFor(() =>
        expect(ctx.replaceScene).toHaveBeenCalledWith(
          VECTOR_SCENE,
          `Open preset "${HOSTILE}" version 1`,
        ),
      );
      expect(ctx.setReadOnlyUntilEdited).toHaveBeenLastCalledWith(null);

      byText<HTMLButtonElement>(row, 'button', 'Rename').click();
      const input = row.querySelector<HTMLInputElement>('input[name="rename"]')!;
      input.value = 'Calm';
      byText<HTMLButtonElement>(row, 'button', 'Save name').click();
      await vi.waitFor(() => expect(server.calls.some((c) => c.method === 'PATCH')).toBe(true));
      expect(server.calls.find((c) => c.method === 'PATCH')!.body).toEqual({ name: 'Calm' });

      const freshRow = await vi.waitFor(() =>
        found<HTMLElement>(root, '[data-testid="preset-row"]'),
      );
      const del = byText<HTMLButtonElement>(freshRow, 'button', 'Delete');
      del.click();
      expect(del.textContent).toBe('Really delete?');
      expect(server.calls.some((c) => c.method === 'DELETE')).toBe(false);
      del.click();
      await vi.waitFor(() => expect(server.calls.some((c) => c.method === 'DELETE')).toBe(true));
    },
  );

  it(
    'refuses a scene link past the size limit with the spec message, copying ' + 'nothing',
    async () => {
      const { noisyScene } = await import('./fixtures');
      const writeText = vi.fn(async () => undefined);
      const { root } = mount({}, noisyScene(400), { clipboard: { writeText } });
      byText<HTMLButtonElement>(root, 'nav button', 'Share').click();
      byText<HTMLButtonElement>(root, 'button', 'Copy link with the scene in the URL').click();
      const error = await vi.waitFor(() => found(root, '[data-testid="scene-link-error"]'));
      expect(error.textContent).toMatch(
        /^This scene is too large for a link \(\d+ characters, the limit is 8000\)\./,
      );
      expect(writeText).not.toHaveBeenCalled();
    },
  );

  it(
    'downloads the open scene as .jetfield.json with the preset metadata, and the file imports ' +
      'back',
    async () => {
      const blobs: Blob[] = [];
      Object.assign(URL, {
        createObjectURL: vi.fn((blob: Blob) => (blobs.push(blob), 'blob:scene')),
        revokeObjectURL: vi.fn(),
      });
      const names: string[] = [];
      vi.spyOn(HTMLAnchorElement.prototype, 'click').mockImplementation(function (
        this: HTMLAnchorElement,
      ) {
        names.push(this.download);
      });
      const { ctx, mounted } = mount(
        { 'GET /api/presets/p1': () => json(200, preset('p1', 'Shot 12', 1, scene3d())) },
        VECTOR_SCENE,
        {
          location: { pathname: '/p/p1', search: '', hash: '', origin: 'http://jet.test' },
        },
      );
      await mounted.ready;
      byText<HTMLButtonElement>(document.body, 'nav button', 'Download .jetfield.json').click();
      expect(names).toEqual(['Shot-12.jetfield.json']);
      const text = await new Promise<string>((resolve) => {
        const reader = new FileReader();
        reader.onload = () => resolve(String(reader.result));
        reader.readAsText(blobs[0]);
      });
      const written = JSON.parse(text);
      expect(written).toEqual({
        ...scene3d(),
        name: 'Shot 12',
        description: HOSTILE,
        meta: { author: HOSTILE, tags: ['wind'] },
      });
      dropFile(document.body, new File([text], 'Shot-12.jetfield.json'));
      await vi.waitFor(() =>
        expect(ctx.replaceScene).toHaveBeenLastCalledWith(written, 'Import Shot-12.jetfield.json'),
      );
    },
  );

  it('copies a small scene link to the clipboard and shows it in an input', async () => {
    const writeText = vi.fn(async () => undefined);
    const { root } = mount({}, VECTOR_SCENE, { clipboard: { writeText } });
    byText<HTMLButtonElement>(root, 'nav button', 'Share').click();
    byText<HTMLButtonElement>(root, 'button', 'Copy link with the scene in the URL').click();
    const input = await vi.waitFor(() =>
      found<HTMLInputElement>(root, '[data-testid="scene-link"]'),
    );
    expect(input.value.startsWith('http://jet.test/#s=1.')).toBe(true);
    expect(writeText).toHaveBeenCalledWith(input.value);
  });
});
