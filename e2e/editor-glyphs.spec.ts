/**
 * A field of many particles stays readable (#20): past a few hundred particles the glyphs thin
 * to small dots, the scene panel hides dots, sigma discs and momentum arrows each on its own,
 * the toggles are remembered across reloads, and with the glyphs hidden the lines are drawn.
 */
import { expect, type Page, test } from '@playwright/test';
import { outputPath } from './outputDir';
import { EditorPage } from './pages/editorPage';

const SIDE = 32;

/** A 2D scene of SIDE x SIDE free particles turning about the box centre (1,024 in all). */
function vortexLattice() {
  const particles = [];
  for (let j = 0; j < SIDE; j++) {
    for (let i = 0; i < SIDE; i++) {
      const x = i + 0.5;
      const y = j + 0.5;
      const momentum = [-(y - SIDE / 2) / SIDE, (x - SIDE / 2) / SIDE];
      particles.push({ position: [x, y], sigma: 1, order: 0, momentum });
    }
  }
  return {
    schemaVersion: 1,
    dim: 2,
    kernel: { a: 1 },
    bounds: { min: [0, 0], max: [SIDE, SIDE] },
    particles,
    elements: [],
  };
}

const probe = (editor: EditorPage, name: string) =>
  editor.viewport.evaluate((el, key) => Number(el.dataset[key] ?? 'NaN'), name);

async function openLattice(page: Page): Promise<EditorPage> {
  await page.addInitScript((text) => {
    if (localStorage.getItem('jetfield.scene') === null)
      localStorage.setItem('jetfield.scene', text);
  }, JSON.stringify(vortexLattice()));
  const editor = new EditorPage(page);
  await editor.open();
  await expect(editor.viewport).toHaveAttribute('data-particle-count', String(SIDE * SIDE));
  return editor;
}

test('a 1,024-particle field thins its glyphs, hides them on demand and shows its lines', async ({
  page,
}) => {
  test.setTimeout(120_000);
  const editor = await openLattice(page);
  // thinned: every particle a small dot, no disc or arrow unless selected or hovered
  await expect.poll(() => probe(editor, 'glyphDots')).toBe(SIDE * SIDE);
  await expect.poll(() => probe(editor, 'lineCount'), { timeout: 60_000 }).toBeGreaterThan(10);
  await page.screenshot({ path: outputPath('screenshots', 'many-particles-thinned.png') });
  expect(await probe(editor, 'glyphBodies')).toBe(0);
  expect(await probe(editor, 'glyphArrows')).toBe(0);
  // hovering a particle draws its disc and arrow
  const [hx, hy] = await editor.client(16.5, 16.5);
  await page.mouse.move(hx + 1, hy);
  await page.mouse.move(hx, hy);
  await expect.poll(() => probe(editor, 'glyphArrows')).toBe(1);
  expect(await probe(editor, 'glyphBodies')).toBe(1);
  // between four particles: nothing hovered
  const [ex, ey] = await editor.client(16, 16);
  await page.mouse.move(ex, ey);
  await expect.poll(() => probe(editor, 'glyphArrows')).toBe(0);

  for (const label of ['particle dots', 'sigma discs', 'momentum arrows'])
    await editor.scenePanel.check(label, false);
  await expect.poll(() => probe(editor, 'glyphDots')).toBe(0);
  expect(await probe(editor, 'glyphBodies')).toBe(0);
  expect(await probe(editor, 'glyphArrows')).toBe(0);
  // the field's lines are there and drawn
  await expect.poll(() => probe(editor, 'lineCount'), { timeout: 60_000 }).toBeGreaterThan(10);
  await expect.poll(() => probe(editor, 'drawnSegments')).toBeGreaterThan(100);
  await page.screenshot({ path: outputPath('screenshots', 'many-particles-glyphs-hidden.png') });

  // remembered: a reload keeps the glyphs hidden
  await page.reload();
  await expect(editor.viewport).toHaveAttribute('data-particle-count', String(SIDE * SIDE));
  for (const label of ['particle dots', 'sigma discs', 'momentum arrows'])
    await expect(editor.scenePanel.field(label).locator('input[type=checkbox]')).not.toBeChecked();
  await expect.poll(() => probe(editor, 'glyphDots')).toBe(0);
  await editor.scenePanel.check('particle dots');
  await expect.poll(() => probe(editor, 'glyphDots')).toBe(SIDE * SIDE);
});

test('a small scene draws every glyph; each toggle hides its own kind only', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  await editor.tool('Add');
  await editor.clickWorld(-1, 0);
  await editor.clickWorld(1, 0);
  await expect(editor.viewport).toHaveAttribute('data-particle-count', '2');
  await expect.poll(() => probe(editor, 'glyphArrows')).toBe(2);
  expect(await probe(editor, 'glyphBodies')).toBe(2);
  await editor.tool('Select');
  await page.keyboard.press('Escape');
  await editor.clickWorld(0, 1.5); // empty space: nothing selected
  const selected = () => page.evaluate(() => window.__jetfield!.selection.particles.length);
  await expect.poll(selected).toBe(0);
  await editor.scenePanel.check('sigma discs', false);
  await expect.poll(() => probe(editor, 'glyphBodies')).toBe(0);
  expect(await probe(editor, 'glyphArrows')).toBe(2);
  expect(await probe(editor, 'glyphDots')).toBe(2);
});
