import { readFileSync } from 'node:fs';
import { expect, type Page, test } from '@playwright/test';
import { outputPath } from './outputDir';
import { EditorPage } from './pages/editorPage';
import { PanelSection } from './pages/panelSection';

/** Seed the autosave with an example scene, so the editor opens on it. */
async function openExample(page: Page, name: string): Promise<EditorPage> {
  const scene = readFileSync(new URL(`../examples/${name}.json`, import.meta.url), 'utf8');
  await page.addInitScript((text) => {
    if (localStorage.getItem('jetfield.scene') === null)
      localStorage.setItem('jetfield.scene', text);
  }, scene);
  const editor = new EditorPage(page);
  await editor.open();
  await editor.waitReady(30_000);
  return editor;
}

const data = async (editor: EditorPage, name: string) =>
  (await editor.viewport.getAttribute(`data-${name}`)) ?? '';
const range = async (editor: EditorPage, name: string) =>
  (await data(editor, name)).split(',').map(Number);

test(
  'lines coloured by vorticity, a vorticity slice under them and tracer trails, ' +
    'remembered across a reload',
  async ({ page }) => {
    test.setTimeout(90_000);
    // the single spin: one 1-jet whose solved gradient is [[0, -1], [1, 0]], vorticity 2
    const editor = await openExample(page, 'spin-2d');
    const flow = new PanelSection(page, 'flow-view');
    await expect(editor.viewport).toHaveAttribute('data-flow-coloring', 'speed');
    await flow.choose('colour lines by', 'vorticity');
    await expect(editor.viewport).toHaveAttribute('data-flow-coloring', 'vorticity');
    // signed: a diverging ramp centred on zero
    const [lo, hi] = await range(editor, 'flow-line-range');
    expect(hi).toBeGreaterThan(0);
    expect(lo).toBeCloseTo(-hi, 6);
    const linesLegend = page.locator('#legend [data-legend="lines"]');
    await expect(linesLegend).toBeVisible();
    await expect(linesLegend).toHaveAttribute('data-scalar', 'vorticity ω');

    await flow.choose('scalar slice', 'vorticity');
    await expect(editor.viewport).toHaveAttribute('data-flow-slice', 'vorticity', {
      timeout: 15_000,
    });
    // the cell nearest the particle (half a cell, 0.01, away): the designed spin's vorticity
    expect(Number(await data(editor, 'flow-slice-centre'))).toBeCloseTo(2, 1);
    const [sliceLo, sliceHi] = await range(editor, 'flow-slice-range');
    expect(sliceLo).toBeCloseTo(-sliceHi, 6);
    await expect(page.locator('#legend [data-legend="slice"]')).toBeVisible();
    await page.screenshot({ path: outputPath('screenshots', 'slice-vorticity-2d.png') });

    // every tracer draws a trail of its last steps; the toggle hides them
    await editor.scenePanel.check('tracers');
    await expect.poll(() => data(editor, 'flow-trails').then(Number)).toBeGreaterThan(300);
    await flow.check('tracer trails', false);
    await expect(editor.viewport).toHaveAttribute('data-flow-trails', '0');
    await editor.scenePanel.check('tracers', false);

    await page.reload();
    await editor.waitReady(30_000);
    await expect(editor.viewport).toHaveAttribute('data-flow-coloring', 'vorticity');
    await expect(editor.viewport).toHaveAttribute('data-flow-slice', 'vorticity', {
      timeout: 15_000,
    });
    await expect(flow.field('tracer trails').locator('input')).not.toBeChecked();
  },
);

test('the dashes move while the page is idle and stand still while a particle is dragged', async ({
  page,
}) => {
  test.setTimeout(90_000);
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(0, 0);
  await editor.waitReady(30_000);
  const flow = new PanelSection(page, 'flow-view');
  await expect(editor.viewport).toHaveAttribute('data-flow-dashes', 'true');
  await expect(editor.viewport).toHaveAttribute('data-flow-animating', 'false');
  await flow.check('animate dashes');
  await expect(editor.viewport).toHaveAttribute('data-flow-animating', 'true');
  const phase = () => data(editor, 'flow-phase');
  const first = await phase();
  await expect.poll(phase, { timeout: 15_000 }).not.toBe(first);

  // press on the particle and drag it: the dashes stop for the whole gesture
  await page.keyboard.press('v');
  const [x, y] = await editor.client(0, 0);
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x + 20, y + 10, { steps: 4 });
  await expect(editor.viewport).toHaveAttribute('data-flow-animating', 'false');
  expect(await data(editor, 'flow-paused')).toContain('gesture');
  const held = await phase();
  await page.mouse.move(x + 40, y + 20, { steps: 6 });
  await editor.animationFrames(20);
  expect(await phase()).toBe(held);
  await page.mouse.up();
  await expect(editor.viewport).toHaveAttribute('data-flow-animating', 'true');
  await expect.poll(phase, { timeout: 15_000 }).not.toBe(held);
});
