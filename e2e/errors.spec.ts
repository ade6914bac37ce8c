import { expect, test } from '@playwright/test';
import { EditorPage } from './pages/editorPage';

/** Answer every scene message of the live session with `reply(revision)` (a mocked server). */
async function mockSession(
  page: import('@playwright/test').Page,
  reply: (revision: number) => object | null,
) {
  await page.routeWebSocket('**/api/session', (ws) => {
    ws.onMessage((message) => {
      const { revision } = JSON.parse(String(message)) as { revision: number };
      const answer = reply(revision);
      if (answer) ws.send(JSON.stringify(answer));
      else ws.close();
    });
  });
}

test.describe('server errors are shown in the page, not a silent blank', () => {
  test('an internal error message', async ({ page }) => {
    await mockSession(page, (revision) => ({
      type: 'error',
      revision,
      path: '',
      message: 'internal server error',
    }));
    const editor = new EditorPage(page);
    await editor.open();
    await editor.clickWorld(0, 0);
    const alert = page.getByRole('alert');
    await expect(alert).toHaveText('internal server error');
    expect(await editor.probe('lineCount')).toBe(0);
  });

  test('an invalid-scene message names the offending field', async ({ page }) => {
    await mockSession(page, (revision) => ({
      type: 'error',
      revision,
      path: '/scene/particles/0/sigma',
      message: 'sigma must be > 0',
    }));
    const editor = new EditorPage(page);
    await editor.open();
    await editor.clickWorld(0.5, 0.5);
    await expect(page.getByRole('alert')).toHaveText(
      'sigma must be > 0 (at /scene/particles/0/sigma)',
    );
  });

  test('a session that closes', async ({ page }) => {
    await mockSession(page, () => null);
    const editor = new EditorPage(page);
    await editor.open();
    await editor.clickWorld(0, 0);
    await expect(page.getByRole('alert')).toContainText('cannot reach the server');
  });

  test('an error tagged with an older revision is ignored', async ({ page }) => {
    await mockSession(page, (revision) => ({
      type: 'error',
      revision: revision - 1,
      path: '',
      message: 'stale',
    }));
    const editor = new EditorPage(page);
    await editor.open();
    await editor.clickWorld(0, 0);
    await expect.poll(() => page.evaluate(() => window.__jetfield!.ignoredMessages)).toBe(1);
    await expect(editor.status).toHaveAttribute('data-state', 'busy');
    await expect(page.getByRole('alert')).toHaveCount(0);
  });

  test('the real server rejects an invalid scene with the field path', async ({ request }) => {
    const scene = {
      schemaVersion: 1,
      dim: 2,
      kernel: { a: 1 },
      bounds: { min: [-1, -1], max: [1, 1] },
      particles: [{ position: [0, 0], sigma: -1, order: 0, momentum: [1, 0] }],
      elements: [],
    };
    const response = await request.post('/api/streamlines', { data: { scene } });
    expect(response.status()).toBe(422);
    const body = await response.json();
    expect(body.detail.path).toBe('/scene/particles/0/sigma');
    expect(typeof body.detail.message).toBe('string');
  });
});
