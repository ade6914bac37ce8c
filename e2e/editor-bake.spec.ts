/**
 * Generated particles (#20): a click on a particle a generator made selects it for inspection
 * (read-only values, its element named), and "Bake into particles" turns the element into its
 * solved particles as one undo step, with the same field.
 */
import { expect, test } from '@playwright/test';
import { EditorPage } from './pages/editorPage';

const scene = {
  schemaVersion: 1,
  dim: 2,
  kernel: { a: 1 },
  bounds: { min: [-3, -2], max: [3, 2] },
  particles: [],
  elements: [
    {
      id: 'ring',
      type: 'circle',
      center: [0, 0],
      radius: 1.2,
      sigma: 0.5,
      speed: 1,
      sampling: { count: 8 },
    },
  ],
};

test('a generated particle is inspected read-only and its element baked in one undo step', async ({
  page,
}) => {
  test.setTimeout(120_000);
  await page.addInitScript((text) => {
    if (localStorage.getItem('jetfield.scene') === null)
      localStorage.setItem('jetfield.scene', text);
  }, JSON.stringify(scene));
  const editor = new EditorPage(page);
  await editor.open();
  await expect(editor.viewport).toHaveAttribute('data-generated-count', '8', { timeout: 60_000 });
  await editor.waitReady(60_000);
  const solved = (await editor.lastSolve())!.particles.filter(
    (p: { element?: string }) => p.element === 'ring',
  ) as { position: number[]; sigma: number; momentum: number[] }[];
  expect(solved).toHaveLength(8);
  const divergence = await editor.maxDivergence();

  await editor.tool('Select');
  const target = solved[2];
  await editor.clickWorld(target.position[0], target.position[1]);
  const view = editor.inspector.root.locator('.generated-particle');
  await expect(view.getByRole('heading', { name: 'Generated particle' })).toBeVisible();
  await expect(view.locator('.generated-of')).toHaveText('of element "ring" (circle), read-only');
  await expect(view.locator('dd[data-value="sigma"]')).toHaveText('0.5');
  const shown = (await view.locator('dd[data-value="momentum p (solved)"]').textContent())!;
  const values = shown.split(',').map(Number);
  values.forEach((v, i) => expect(v).toBeCloseTo(target.momentum[i], 4));
  // read-only: no input for its values
  await expect(view.locator('input')).toHaveCount(0);
  // drawn in full, in the selection colour
  await expect(editor.viewport).toHaveAttribute('data-glyph-arrows', '8');

  const undoBefore = await page.evaluate(() => window.__jetfield!.undoCount);
  await view.getByRole('button', { name: 'Bake into particles' }).click();
  await expect.poll(async () => (await editor.scene()).elements.length).toBe(0);
  const baked = (await editor.scene()).particles;
  expect(baked).toHaveLength(8);
  expect(baked.map((p) => p.position)).toEqual(solved.map((p) => p.position));
  expect(baked.every((p) => p.element === undefined && p.momentum !== undefined)).toBe(true);
  expect(await page.evaluate(() => window.__jetfield!.undoCount)).toBe(undoBefore + 1);
  expect(await page.evaluate(() => window.__jetfield!.selection.particles.length)).toBe(8);
  // the same field: the baked particles carry the solved momenta
  await editor.waitReady(60_000);
  expect(await editor.maxDivergence()).toBeLessThan(Math.max(1e-6, 10 * divergence));

  await page.keyboard.press('Control+z');
  await expect.poll(async () => (await editor.scene()).elements.length).toBe(1);
  expect((await editor.scene()).particles).toHaveLength(0);
});
