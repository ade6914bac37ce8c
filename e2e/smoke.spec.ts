import { readFileSync } from 'node:fs';
import { expect, test } from '@playwright/test';
import { outputPath } from './outputDir';
import { EditorPage } from './pages/editorPage';

const smoke = (editor: EditorPage) => editor.page.evaluate(() => window.__jetfield!.smoke);
const frames = async (editor: EditorPage) =>
  Number(await editor.viewport.getAttribute('data-frames'));

test('2D smoke: a puff is carried along the flow, mass kept; pause stops, reset clears', async ({
  page,
}) => {
  // a loaded machine draws few frames a second with SwiftShader
  test.setTimeout(90_000);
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

test('3D smoke: the tornado spins a puff up its axis (y), mass kept; pause stops', async ({
  page,
}) => {
  // the first 3D solve compiles the server's kernels; SwiftShader draws few frames a second
  test.setTimeout(120_000);
  const tornado = readFileSync(new URL('../examples/tornado.json', import.meta.url), 'utf8');
  await page.addInitScript((text) => localStorage.setItem('jetfield.scene', text), tornado);
  const editor = new EditorPage(page);
  await editor.open();
  await editor.waitReady(60_000);
  await expect(editor.viewport).toHaveAttribute('data-dim', '3');

  // the box centre (0, 2, 0) is on the helix's axis, half way up
  await editor.scenePanel.button('Puff at centre');
  await expect(editor.viewport).toHaveAttribute('data-smoke', 'true');
  await expect(editor.viewport).toHaveAttribute('data-animating', 'true');
  const start = await smoke(editor);
  expect(start).toMatchObject({ dim: 3, enabled: true, playing: true });
  expect(start.centroid).toHaveLength(3);
  expect(Math.abs(start.centroid![1] - 2)).toBeLessThan(0.3);

  // SwiftShader on a loaded machine may draw only a few 3D frames a second
  await expect
    .poll(async () => (await smoke(editor)).steps, { timeout: 60_000 })
    .toBeGreaterThan(start.steps + 8);
  const risen = await smoke(editor);
  expect(risen.centroid![1] - start.centroid![1]).toBeGreaterThan(0.05);
  expect(Math.abs(risen.total / start.total - 1)).toBeLessThan(0.05);
  await page.screenshot({ path: outputPath('screenshots', 'smoke-3d.png') });

  await editor.scenePanel.button('Pause');
  await expect(editor.viewport).toHaveAttribute('data-animating', 'false');
  await editor.animationFrames(2);
  const paused = await smoke(editor);
  await editor.animationFrames(20);
  expect((await smoke(editor)).steps).toBe(paused.steps);

  await editor.scenePanel.button('Reset smoke');
  await expect.poll(async () => (await smoke(editor)).total).toBe(0);
  await editor.scenePanel.check('smoke', false);
  await expect(editor.viewport).toHaveAttribute('data-smoke', 'false');
});
