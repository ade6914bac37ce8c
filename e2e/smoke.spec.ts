import { expect, test } from '@playwright/test';
import { outputPath } from './outputDir';
import { EditorPage } from './pages/editorPage';

const smoke = (editor: EditorPage) => editor.page.evaluate(() => window.__jetfield!.smoke);
const frames = async (editor: EditorPage) =>
  Number(await editor.viewport.getAttribute('data-frames'));

test('2D smoke: a puff is carried along the flow, mass kept; pause stops, reset clears', async ({
  page,
}) => {
  const editor = new EditorPage(page);
  await editor.open();
  // the default particle: momentum +x at (-1, 0)
  await editor.clickWorld(-1, 0);
  await editor.waitReady(30_000);

  await editor.scenePanel.check('smoke');
  await expect(editor.viewport).toHaveAttribute('data-smoke', 'true');
  await expect(editor.viewport).toHaveAttribute('data-animating', 'true');
  expect(await smoke(editor)).toMatchObject({ enabled: true, playing: true, total: 0 });

  // the smoke tool (S) places a puff where clicked, without touching the scene
  await page.keyboard.press('s');
  await expect.poll(() => page.evaluate(() => window.__jetfield!.tool)).toBe('smoke');
  await editor.clickWorld(-1.2, 0);
  await expect.poll(async () => (await smoke(editor)).total).toBeGreaterThan(0);
  expect((await editor.scene()).particles).toHaveLength(1);
  const start = await smoke(editor);
  // (it may have drifted a few frames already)
  expect(Math.abs(start.centroid![0] + 1.2)).toBeLessThan(0.3);

  // a number of animation frames (SwiftShader on a loaded machine may draw only ~10 a second)
  await expect
    .poll(async () => (await smoke(editor)).steps, { timeout: 15_000 })
    .toBeGreaterThan(start.steps + 15);
  const moved = await smoke(editor);
  expect(moved.centroid![0] - start.centroid![0]).toBeGreaterThan(0.05);
  expect(Math.abs(moved.centroid![1] - start.centroid![1])).toBeLessThan(0.05);
  // the divergence-free field keeps the mass up to the interpolation error
  expect(Math.abs(moved.total / start.total - 1)).toBeLessThan(0.02);
  await page.screenshot({ path: outputPath('screenshots', 'smoke-2d.png') });

  // paused: the loop stops; after the frame already asked for, thirty frames draw nothing
  await editor.scenePanel.button('Pause');
  await expect(editor.viewport).toHaveAttribute('data-animating', 'false');
  await editor.animationFrames(2);
  const paused = await smoke(editor);
  const stopped = await frames(editor);
  await editor.animationFrames(30);
  expect(await frames(editor)).toBe(stopped);
  expect((await smoke(editor)).steps).toBe(paused.steps);
  expect((await smoke(editor)).playing).toBe(false);

  await editor.scenePanel.button('Reset smoke');
  await expect.poll(async () => (await smoke(editor)).total).toBe(0);
  expect((await smoke(editor)).centroid).toBeNull();

  // the emitter adds smoke while it plays
  await editor.scenePanel.check('emitter');
  await editor.scenePanel.button('Play');
  await expect
    .poll(async () => (await smoke(editor)).total, { timeout: 15_000 })
    .toBeGreaterThan(0);
  const first = (await smoke(editor)).total;
  await expect
    .poll(async () => (await smoke(editor)).total, { timeout: 15_000 })
    .toBeGreaterThan(2 * first);

  await editor.scenePanel.check('smoke', false);
  await expect(editor.viewport).toHaveAttribute('data-smoke', 'false');
  await expect(editor.viewport).toHaveAttribute('data-animating', 'false');
});
