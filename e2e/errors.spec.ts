import { expect, test } from '@playwright/test';
import { EditorPage } from './pages/editorPage';

test.describe('server errors are shown in the page, not a silent blank', () => {
  test('a 500 answer', async ({ page }) => {
    await page.route('**/api/streamlines', (route) =>
      route.fulfill({
        status: 500,
        contentType: 'application/json',
        body: JSON.stringify({ detail: { path: '', message: 'internal server error' } }),
      }),
    );
    const editor = new EditorPage(page);
    await editor.open();
    await editor.clickWorld(0, 0);
    const alert = page.getByRole('alert');
    await expect(alert).toHaveText('server error 500: internal server error');
    expect(await editor.probe('lineCount')).toBe(0);
  });

  test('a 422 answer names the offending field', async ({ page }) => {
    await page.route('**/api/streamlines', (route) =>
      route.fulfill({
        status: 422,
        contentType: 'application/json',
        body: JSON.stringify({ detail: { path: '/scene/particles/0/sigma', message: 'sigma must be > 0' } }),
      }),
    );
    const editor = new EditorPage(page);
    await editor.open();
    await editor.clickWorld(0.5, 0.5);
    await expect(page.getByRole('alert')).toHaveText(
      'server error 422: sigma must be > 0 (at /scene/particles/0/sigma)',
    );
  });

  test('an unreachable server', async ({ page }) => {
    await page.route('**/api/streamlines', (route) => route.abort('connectionrefused'));
    const editor = new EditorPage(page);
    await editor.open();
    await editor.clickWorld(0, 0);
    await expect(page.getByRole('alert')).toContainText('cannot reach the server');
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
