/**
 * The editor as artists expect (#20): typed values are stored as typed, sigma's slider follows
 * the scene box, refusals are said next to their field, messages appear once in a place that
 * never moves the toolbar, Esc closes the dialogs, a new export target clears the old report.
 */
import { expect, type Page, test } from '@playwright/test';
import { DialogsPage } from './pages/dialogs';
import { EditorPage } from './pages/editorPage';

type Bounds = { min: number[]; max: number[] };

/** Open the editor on a 2D scene of one free particle at the box centre, and select it. */
async function openWithParticle(page: Page, bounds: Bounds, sigma: number) {
  const centre = bounds.min.map((lo, i) => (lo + bounds.max[i]) / 2);
  const scene = {
    schemaVersion: 1,
    dim: 2,
    kernel: { a: 1 },
    bounds,
    particles: [{ position: centre, sigma, order: 0, momentum: [0.123456, -0.987654] }],
    elements: [],
  };
  await page.addInitScript((text) => {
    if (localStorage.getItem('jetfield.scene') === null)
      localStorage.setItem('jetfield.scene', text);
  }, JSON.stringify(scene));
  const editor = new EditorPage(page);
  await editor.open();
  await page.locator('#toolbar').getByRole('button', { name: 'Select', exact: true }).click();
  await editor.clickWorld(centre[0], centre[1]);
  await expect
    .poll(() => page.evaluate(() => window.__jetfield!.selection.particles.length))
    .toBe(1);
  await expect(editor.inspector.field('vx')).toBeVisible();
  return editor;
}

const particle = (page: Page) =>
  page.evaluate(
    () => window.__jetfield!.scene.particles[0] as { sigma: number; momentum: number[] },
  );

test('typed momentum and sigma are stored exactly as typed', async ({ page }) => {
  const editor = await openWithParticle(page, { min: [-3, -2], max: [3, 2] }, 0.5);
  await editor.inspector.setNumber('vx', 0.5);
  await expect.poll(async () => (await particle(page)).momentum).toEqual([0.5, -0.987654]);
  await editor.inspector.setNumber('vy', 2);
  await expect.poll(async () => (await particle(page)).momentum).toEqual([0.5, 2]);
  await editor.inspector.setNumber('sigma', 0.777);
  await expect.poll(async () => (await particle(page)).sigma).toBe(0.777);
});

test("sigma's slider spans the diagonal of a 100-unit box; refusals are said by the field", async ({
  page,
}) => {
  const editor = await openWithParticle(page, { min: [0, 0], max: [100, 100] }, 6.25);
  const sigma = editor.inspector.field('sigma');
  await expect(sigma.locator('input.tp-txtv_i')).toHaveValue('6.25');
  await editor.inspector.setNumber('sigma', 10);
  await expect.poll(async () => (await particle(page)).sigma).toBe(10);
  // the slider's track ends at the diagonal: the knob's share of it is 10 / (diagonal - min)
  const diagonal = 100 * Math.SQRT2;
  const share = (10 - diagonal / 1000) / (diagonal - diagonal / 1000);
  const width = await sigma
    .locator('.tp-sldv_k')
    .evaluate((knob) => parseFloat((knob as HTMLElement).style.width));
  expect(width).toBeCloseTo(share * 100, 2);

  const message = editor.inspector.root.locator('.field-message');
  const input = sigma.locator('input.tp-txtv_i');
  for (const text of ['-1', 'abc']) {
    await input.fill(text);
    await input.press('Enter');
    await expect(message).toHaveText(
      /^sigma (must be greater than 0|"abc" is not a number); kept 10$/,
    );
    await expect(input).toHaveValue('10');
    expect((await particle(page)).sigma).toBe(10);
  }
});

test('a message shows once, in a place that does not move the toolbar', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  const toolbar = page.locator('#toolbar');
  const viewport = editor.viewport;
  const before = [await toolbar.boundingBox(), await viewport.boundingBox()];
  const long =
    'this message is long enough to wrap a toolbar row onto two or three lines if it sat ' +
    'in it, which it must not do; '.repeat(4);
  // a refused file: an error message from the dialogs
  const dialogs = new DialogsPage(page);
  await dialogs.dropFile('bad.jetfield.json', JSON.stringify({ schemaVersion: 1, note: long }));
  await expect(editor.status).toHaveAttribute('data-state', 'error');
  const text = (await editor.status.textContent()) ?? '';
  expect(text).toMatch(/^bad\.jetfield\.json was not opened/);
  await expect(page.getByText(text, { exact: true }).filter({ visible: true })).toHaveCount(1);
  await expect(page.getByRole('alert').filter({ visible: true })).toHaveCount(1);
  expect([await toolbar.boundingBox(), await viewport.boundingBox()]).toEqual(before);
  // it stays until dismissed
  await page.getByRole('button', { name: 'Dismiss the message' }).click();
  await expect(editor.status).not.toHaveAttribute('data-state', 'error');
  await expect(page.getByRole('button', { name: 'Dismiss the message' })).toBeHidden();
});

test('Esc closes the gallery and the other dialogs', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open({ gallery: true });
  const dialogs = new DialogsPage(page);
  await expect(dialogs.gallery).toBeVisible();
  await page.keyboard.press('Escape');
  await expect(dialogs.gallery).toBeHidden();
  for (const [name, dialog] of [
    ['Gallery', dialogs.gallery],
    ['Presets', dialogs.presets],
    ['Save', dialogs.save],
    ['Share', dialogs.share],
    ['Export', dialogs.exporter],
  ] as const) {
    await dialogs.toolbar(name).click();
    await expect(dialog).toBeVisible();
    await page.keyboard.press('Escape');
    await expect(dialog).toBeHidden();
  }
});

test('a new export target clears the report of the previous one', async ({ page }) => {
  test.setTimeout(90_000);
  await openWithParticle(page, { min: [-3, -2], max: [3, 2] }, 0.5);
  const dialogs = new DialogsPage(page);
  await dialogs.openExport();
  await dialogs.exporter.getByLabel('Target').selectOption('numpy');
  await dialogs.exportAndDownload();
  const report = dialogs.exporter.getByTestId('export-report');
  await expect(report).toContainText('max |div u|');
  await dialogs.exporter.getByLabel('Target').selectOption('houdini');
  await expect(report).toBeEmpty();
});
