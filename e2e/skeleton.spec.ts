import { expect, test } from '@playwright/test';
import { EditorPage } from './pages/editorPage';

test('the API answers health and serves its OpenAPI document', async ({ request }) => {
  const health = await request.get('/api/health');
  expect(health.status()).toBe(200);
  expect(await health.json()).toEqual({ status: 'ok' });
  const openapi = await (await request.get('/openapi.json')).json();
  expect(Object.keys(openapi.paths)).toEqual(
    expect.arrayContaining(['/api/health', '/api/streamlines']),
  );
});

test('a click places the particle and its streamlines arrive and are drawn', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  await expect(editor.status).toContainText('Click inside the box');
  expect(await editor.probe('particleCount')).toBe(0);
  expect(await editor.probe('lineCount')).toBe(0);

  await editor.clickWorld(1, 0.5);
  await editor.waitReady();

  const scene = await editor.scene();
  expect(scene.particles).toHaveLength(1);
  const [px, py] = scene.particles[0].position;
  // one pixel is 6.3 / 1000 world units here; allow two
  expect(Math.abs(px - 1)).toBeLessThan(0.013);
  expect(Math.abs(py - 0.5)).toBeLessThan(0.013);
  expect(await editor.probe('particleCount')).toBe(1);

  const lines = await editor.probe('lineCount');
  const vertices = await editor.probe('vertexCount');
  const served = await page.evaluate(() => window.__jetfield!.lastResult!.lines.length);
  expect(lines).toBeGreaterThan(0);
  expect(lines).toBe(served);
  expect(vertices).toBeGreaterThanOrEqual(2 * lines);
  await expect.poll(() => editor.probe('drawnSegments')).toBe(await editor.expectedSegments());
  expect(await editor.probe('drawnSegments')).toBeGreaterThan(0);
  await expect(editor.status).toHaveText(new RegExp(`^${lines} streamlines`));
});

test(
  'a second click adds a second particle, Ctrl+Z removes it again, and idle frames are not redrawn',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await editor.open();
    await editor.clickWorld(-1, 0);
    await editor.waitReady();
    const firstLines = await page.evaluate(() =>
      JSON.stringify(window.__jetfield!.lastResult!.lines),
    );

    await editor.clickWorld(1.5, -0.5);
    await expect.poll(async () => (await editor.scene()).particles.length).toBe(2);
    await editor.waitReady();
    expect((await editor.scene()).particles[1].position[0]).toBeGreaterThan(1.4);
    const secondLines = await page.evaluate(() =>
      JSON.stringify(window.__jetfield!.lastResult!.lines),
    );
    expect(secondLines).not.toBe(firstLines);

    await page.keyboard.press('Control+z');
    await expect.poll(async () => (await editor.scene()).particles.length).toBe(1);
    await editor.waitReady();
    expect((await editor.scene()).particles[0].position[0]).toBeLessThan(-0.9);
    const undoneLines = await page.evaluate(() =>
      JSON.stringify(window.__jetfield!.lastResult!.lines),
    );
    expect(undoneLines).toBe(firstLines);

    // render on demand: nothing changes, so no frame is drawn. Counted in the page's animation
    // frames (a render loop would draw in every one): after the one that draws what was asked for
    // already, thirty more (half a second at 60 Hz) pass without a frame
    await editor.animationFrames(2);
    const frames = await editor.probe('frames');
    await editor.animationFrames(30);
    expect(await editor.probe('frames')).toBe(frames);
  },
);

test('a click outside the scene box places nothing', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(0, 2.1);
  // the click was handled: it answered with the short hint (the start hint is a longer one);
  // the same handler adds a particle for a click inside, so it is in the scene by now if any
  await expect(editor.status).toHaveText('Click inside the box (x -3…3, y -2…2).');
  expect((await editor.scene()).particles).toHaveLength(0);
});
