import { expect, type Page, test } from '@playwright/test';
import { DialogsPage, sceneFile } from './pages/dialogs';
import { EditorPage } from './pages/editorPage';

/** A small 2D scene of `n` free particles on a ring. */
function ring(n: number) {
  const particles = Array.from({ length: n }, (_, i) => {
    const t = (2 * Math.PI * i) / n;
    return {
      position: [Math.cos(t), Math.sin(t)],
      sigma: 0.5,
      order: 0,
      momentum: [-Math.sin(t), Math.cos(t)],
    };
  });
  const bounds = { min: [-2, -2], max: [2, 2] };
  return { schemaVersion: 1, dim: 2, kernel: { a: 1 }, bounds, particles, elements: [] };
}

const unique = () => `${Date.now().toString(36)}${Math.floor(Math.random() * 1e6).toString(36)}`;

/** The HTTP status of a change sent from the page itself, with `authorization` if given. */
async function statusOf(
  page: Page,
  method: string,
  path: string,
  authorization: string | null,
): Promise<number> {
  return page.evaluate(
    async ([m, p, auth]) => {
      const headers: Record<string, string> = { 'Content-Type': 'application/json' };
      if (auth !== null) headers.Authorization = auth;
      const body = m === 'DELETE' ? undefined : JSON.stringify({ name: 'Taken over' });
      return (await fetch(p, { method: m, headers, body })).status;
    },
    [method, path, authorization] as const,
  );
}

/** Open a link in a new page of the context, once the editor has started. */
async function openLink(context: import('@playwright/test').BrowserContext, link: string) {
  const page = await context.newPage();
  await page.goto(link);
  await page.waitForFunction(() => window.__jetfield !== undefined);
  return { page, dialogs: new DialogsPage(page) };
}

test(
  'a second browser without the token can view and copy a preset but not rename or delete ' +
    'it; the edit link lets it',
  async ({ page, browser }) => {
    test.setTimeout(90_000); // three editor pages in two browser contexts
    const editor = new EditorPage(page);
    await editor.open();
    const owner = new DialogsPage(page);
    await owner.dismissGallery();
    const name = `Owned ${unique()}`;
    await owner.importFile(sceneFile('owned.jetfield.json', ring(5)));
    await owner.saveNew({ name });
    await owner.toolbar('Share').click();
    const shareLink = await owner.share.getByTestId('share-link').inputValue();
    const editLink = await owner.share.getByTestId('edit-link').inputValue();
    await owner.share.getByRole('button', { name: 'Close Share' }).click();
    const id = new URL(shareLink).pathname.split('/').pop()!;
    expect(editLink).toMatch(new RegExp(`/p/${id}#edit=[A-Za-z0-9_-]{43,}$`));
    const ownerRow = await owner.presetRow(name);
    await expect(ownerRow.getByRole('button', { name: 'Rename' })).toHaveCount(1);

    // a colleague with the share link only
    const colleague = await browser.newContext();
    const viewer = await openLink(colleague, shareLink);
    await expect(viewer.dialogs.message).toHaveText(
      `Opened preset "${name}" version 1, read-only until you edit it`,
    );
    expect(await statusOf(viewer.page, 'PATCH', `/api/presets/${id}`, null)).toBe(401);
    expect(await statusOf(viewer.page, 'DELETE', `/api/presets/${id}`, null)).toBe(401);
    const guess = `Bearer ${'A'.repeat(43)}`;
    expect(await statusOf(viewer.page, 'PATCH', `/api/presets/${id}`, guess)).toBe(403);
    expect(await statusOf(viewer.page, 'DELETE', `/api/presets/${id}`, guess)).toBe(403);
    // not published: in neither of its lists
    await viewer.dialogs.toolbar('Presets').click();
    await viewer.dialogs.presets.getByLabel('Search').fill(name);
    await expect(viewer.dialogs.presets.getByTestId('presets-total')).toHaveText(
      'No presets match in the team library.',
    );
    await expect(viewer.dialogs.presets.getByTestId('preset-row')).toHaveCount(0);
    await viewer.dialogs.presets.getByRole('button', { name: 'Close Presets' }).click();
    await viewer.dialogs.toolbar('Save').click();
    const versionButton = viewer.dialogs.save.getByRole('button', { name: /^Save as new version/ });
    await expect(versionButton).toHaveText('Save as new version of a copy');
    await viewer.dialogs.save.getByRole('button', { name: 'Close Save preset' }).click();

    // published, it shows in the colleague's team library, still without rename or delete
    await ownerRow.getByRole('button', { name: 'Publish' }).click();
    await expect(owner.message).toHaveText(`Published "${name}" to the team library`);
    const teamRow = await viewer.dialogs.presetRow(name);
    await expect(viewer.dialogs.presets.getByTestId('presets-team')).toContainText(name);
    await expect(teamRow.getByRole('button', { name: 'Rename' })).toHaveCount(0);
    await expect(teamRow.getByRole('button', { name: 'Delete' })).toHaveCount(0);
    await expect(teamRow.getByRole('button', { name: 'Duplicate' })).toHaveCount(1);

    // the edit link hands over the token: kept in this browser, gone from the address bar
    const editor2 = await openLink(colleague, editLink);
    await expect.poll(() => editor2.page.url()).toBe(shareLink);
    expect(
      await editor2.page.evaluate(() => localStorage.getItem('jetfield.editTokens')),
    ).toContain(id);
    const mineRow = await editor2.dialogs.presetRow(name);
    await expect(editor2.dialogs.presets.getByTestId('presets-mine')).toContainText(name);
    await mineRow.getByRole('button', { name: 'Rename' }).click();
    await mineRow.locator('input[name="rename"]').fill(`${name} renamed`);
    await mineRow.getByRole('button', { name: 'Save name' }).click();
    await expect(editor2.dialogs.message).toHaveText(`Renamed to "${name} renamed"`);
    const seen = await page.request.get(`/api/presets/${id}`);
    expect((await seen.json()).name).toBe(`${name} renamed`);

    const renamedRow = await editor2.dialogs.presetRow(`${name} renamed`);
    const remove = renamedRow.getByRole('button', { name: 'Delete' });
    await remove.click();
    await renamedRow.getByRole('button', { name: 'Really delete?' }).click();
    await expect(editor2.dialogs.message).toHaveText(`Deleted "${name} renamed"`);
    expect((await page.request.get(`/api/presets/${id}`)).status()).toBe(404);
    await colleague.close();
  },
);
