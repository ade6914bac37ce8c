import { execFileSync } from 'node:child_process';
import { readFile } from 'node:fs/promises';
import { resolve } from 'node:path';
import { expect, test } from '@playwright/test';
import { DialogsPage, sceneFile } from './pages/dialogs';
import { EditorPage } from './pages/editorPage';

/** A 2D scene of `n` free particles on a ring (deterministic). */
function ring(n: number, dim: 2 | 3 = 2) {
  const particles = Array.from({ length: n }, (_, i) => {
    const t = (2 * Math.PI * i) / n;
    const position =
      dim === 2 ? [Math.cos(t), Math.sin(t)] : [Math.cos(t), Math.sin(t), 0.2 * Math.sin(3 * t)];
    const momentum = dim === 2 ? [-Math.sin(t), Math.cos(t)] : [-Math.sin(t), Math.cos(t), 0];
    return { position, sigma: 0.5, order: 0, momentum };
  });
  const box = dim === 2 ? { min: [-2, -2], max: [2, 2] } : { min: [-2, -2, -2], max: [2, 2, 2] };
  return { schemaVersion: 1, dim, kernel: { a: 1 }, bounds: box, particles, elements: [] };
}

const HOSTILE = '<script>window.__pwned = 1</script><img src=x onerror="window.__pwned = 2">';
const unique = () => `${Date.now().toString(36)}${Math.floor(Math.random() * 1e6).toString(36)}`;

async function openEditor(page: import('@playwright/test').Page) {
  const editor = new EditorPage(page);
  await editor.open();
  const dialogs = new DialogsPage(page);
  await dialogs.dismissGallery();
  return { editor, dialogs };
}

test(
  'save a preset, open its share link in a fresh context, edit, save a new version, ' +
    'see both versions',
  async ({ page, browser }) => {
    const { dialogs } = await openEditor(page);
    const name = `Ring ${unique()} ${HOSTILE}`;
    await dialogs.importFile(sceneFile('ring.jetfield.json', ring(6)));
    await expect(dialogs.message).toHaveText('Opened file ring.jetfield.json');
    await dialogs.saveNew({ name, description: HOSTILE, tags: 'e2e, ring', author: 'Playwright' });
    const link = await dialogs.shareLink();
    expect(link).toMatch(/\/p\/[A-Za-z0-9_-]{22,}$/);

    const fresh = await browser.newContext();
    const other = await fresh.newPage();
    const editor2 = new EditorPage(other);
    await other.goto(link);
    await other.waitForFunction(() => window.__jetfield !== undefined);
    const dialogs2 = new DialogsPage(other);
    await expect(dialogs2.message).toHaveText(
      `Opened preset "${name}" version 1, read-only until you edit it`,
    );
    await expect(dialogs2.gallery).toBeHidden();
    expect((await editor2.scene()).particles).toHaveLength(6);

    await editor2.tool('Add');
    await editor2.clickWorld(1.5, -1.5);
    await expect.poll(async () => (await editor2.scene()).particles.length).toBe(7);
    await dialogs2.saveVersion();
    await expect(dialogs2.message).toContainText('version 2');

    const row = await dialogs2.presetRow(name);
    await row.getByRole('button', { name: 'Versions' }).click();
    await expect(row.getByTestId('preset-version')).toHaveCount(2);
    await row.getByRole('button', { name: 'Open version 1' }).click();
    await expect.poll(async () => (await editor2.scene()).particles.length).toBe(6);
    await fresh.close();
  },
);

test(
  'a preset name with <script> and <img onerror> shows as text in the library and runs nothing',
  async ({ page }) => {
    const { dialogs } = await openEditor(page);
    const name = `Evil ${unique()} ${HOSTILE}`;
    await dialogs.importFile(sceneFile('evil.jetfield.json', ring(3)));
    await dialogs.saveNew({ name, description: HOSTILE });
    const row = await dialogs.presetRow(name);
    await expect(row.getByTestId('preset-name')).toHaveText(name);
    await expect(row.locator('.jf-description')).toHaveText(HOSTILE);
    expect(await page.evaluate(() => (window as { __pwned?: number }).__pwned)).toBeUndefined();
    expect(await page.locator('img[src="x"]').count()).toBe(0);
  },
);

test(
  'an invalid file (picked or dropped) is refused with the path of the first error and the open ' +
    'scene is kept',
  async ({ page }) => {
    const { editor, dialogs } = await openEditor(page);
    await dialogs.importFile(sceneFile('good.jetfield.json', ring(4)));
    await expect.poll(async () => (await editor.scene()).particles.length).toBe(4);
    const bad = ring(4) as { particles: Record<string, unknown>[] };
    delete bad.particles[2].sigma;
    await dialogs.importFile(sceneFile('bad.jetfield.json', bad));
    await expect(dialogs.message).toHaveText(
      'bad.jetfield.json was not opened: sigma is required at /particles/2/sigma',
    );
    await expect(dialogs.message).toHaveAttribute('role', 'alert');
    await dialogs.importFile(sceneFile('future.jetfield.json', { ...ring(1), schemaVersion: 99 }));
    await expect(dialogs.message).toHaveText(
      'future.jetfield.json was not opened: schemaVersion 99 is newer than this Jetfield ' +
        'supports (1)',
    );
    await dialogs.dropFile(
      'dropped.jetfield.json',
      JSON.stringify({ ...ring(2), bounds: { min: [1, -1], max: [-1, 1] } }),
    );
    await expect(dialogs.message).toHaveText(
      'dropped.jetfield.json was not opened: max -1 is not greater than min 1 on axis 0 at ' +
        '/bounds/max/0',
    );
    expect((await editor.scene()).particles).toHaveLength(4);
    await dialogs.dropFile('dropped-ok.jetfield.json', JSON.stringify(ring(3)));
    await expect(dialogs.message).toHaveText('Opened file dropped-ok.jetfield.json');
    expect((await editor.scene()).particles).toHaveLength(3);
  },
);

test('a link with the scene in the URL opens that scene', async ({ page }) => {
  const { dialogs } = await openEditor(page);
  await dialogs.importFile(sceneFile('ring.jetfield.json', ring(5)));
  await dialogs.toolbar('Share').click();
  await dialogs.share.getByRole('button', { name: 'Copy link with the scene in the URL' }).click();
  const link = await dialogs.share.getByTestId('scene-link').inputValue();
  expect(link).toMatch(/\/#s=1\.[A-Za-z0-9_-]+$/);

  const other = await page.context().browser()!.newContext();
  const page2 = await other.newPage();
  await page2.goto(link);
  await page2.waitForFunction(() => window.__jetfield !== undefined);
  await expect(new DialogsPage(page2).message).toHaveText('Opened the scene from the link');
  expect((await new EditorPage(page2).scene()).particles).toHaveLength(5);
  await other.close();
});

test(
  'export a small FGA for Unreal directly, with the axis preset shown and the divergence report',
  async ({ page }) => {
    const { dialogs } = await openEditor(page);
    await dialogs.importFile(sceneFile('ring3d.jetfield.json', ring(6, 3)));
    await dialogs.openExport();
    await dialogs.exporter.getByLabel('Target').selectOption('unreal');
    await expect(dialogs.exporter.getByLabel('Axes')).toHaveValue('unreal');
    await expect(dialogs.exporter.getByTestId('export-axes')).toContainText(
      'host (x, y, z) = our (x, z, y)',
    );
    await dialogs.setResolution([200, 8, 6]);
    await expect(dialogs.exporter.locator('[data-code="fga-size"]')).toBeVisible();
    await dialogs.exporter.getByRole('button', { name: 'Resample to 128' }).click();
    await expect(dialogs.exporter.getByLabel('Resolution x')).toHaveValue('128');
    await dialogs.setResolution([8, 6, 4]);
    const download = await dialogs.exportAndDownload();
    expect(download.suggestedFilename()).toMatch(/\.fga$/);
    const text = await readFile(await download.path(), 'ascii');
    // Unreal preset: (x, y, z) -> (x, z, y), so sizes 8, 4, 6 and bounds x100
    expect(text.split('\n').slice(0, 3)).toEqual(['8,4,6,', '-200,-200,-200,', '200,200,200,']);
    await expect(dialogs.exporter.getByTestId('export-report')).toContainText(
      'max |div u| on the grid (finite differences)',
    );
  },
);

test("a sequence export writes every frame in the dialog's axes and custom bounds", async ({
  page,
}) => {
  test.setTimeout(90_000);
  const { dialogs } = await openEditor(page);
  await dialogs.importFile(sceneFile('ring3d.jetfield.json', ring(6, 3)));
  await dialogs.openExport();
  await dialogs.exporter.getByLabel('Target').selectOption('unreal');
  await dialogs.exporter.getByLabel('Custom bounds (instead of the scene’s)').check();
  for (const [axis, half] of [['x', 2], ['y', 3], ['z', 1]] as const) {
    await dialogs.exporter.getByLabel(`Bounds min ${axis}`).fill(String(-half));
    await dialogs.exporter.getByLabel(`Bounds max ${axis}`).fill(String(half));
  }
  const part = dialogs.exporter.getByTestId('sequence-export');
  await part.getByTestId('sequence-format').selectOption('fga');
  await part.getByTestId('sequence-cells').fill('4');
  await part.getByTestId('sequence-first').fill('1');
  await part.getByTestId('sequence-last').fill('2');
  const download = page.waitForEvent('download');
  await part.getByRole('button', { name: 'Export sequence (background job)' }).click();
  const zip = await (await download).path();
  const heads = execFileSync(resolve('.venv/bin/python'), [
    '-c',
    'import sys, zipfile\n' +
      'z = zipfile.ZipFile(sys.argv[1])\n' +
      'for n in sorted(z.namelist()): print(n, z.read(n).decode().split("\\n")[1:3])',
    zip,
  ])
    .toString()
    .trim()
    .split('\n');
  // Unreal: host (x, y, z) = our (x, z, y), centimetres: the box's y and z swap, times 100
  expect(heads).toHaveLength(2);
  for (const head of heads)
    expect(head).toMatch(/\.fga \['-200,-100,-300,', '200,100,300,'\]$/);
});

test('export a small NPZ, then a big one as a job with progress and Cancel', async ({ page }) => {
  test.setTimeout(90_000);
  const { dialogs } = await openEditor(page);
  await dialogs.importFile(sceneFile('ring3d.jetfield.json', ring(150, 3)));
  await dialogs.openExport();
  await dialogs.exporter.getByLabel('Target').selectOption('numpy');
  await dialogs.setResolution([10, 8, 6]);
  const small = await dialogs.exportAndDownload();
  expect(small.suggestedFilename()).toMatch(/\.npz$/);
  const bytes = await readFile(await small.path());
  expect(bytes.subarray(0, 2).toString('latin1')).toBe('PK');

  await dialogs.setResolution([256, 256, 256]);
  await expect(dialogs.exporter.locator('[data-code="job"]')).toBeVisible();
  await dialogs.exporter.getByRole('button', { name: 'Export (background job)' }).click();
  const progress = dialogs.exporter.getByTestId('export-progress-text');
  await expect(progress).toHaveText(/^Running: \d+% — (about .+ left|estimating time left)$/);
  await dialogs.exporter.getByRole('button', { name: 'Cancel export' }).click();
  await expect(progress).toHaveText(/^Cancelled at \d+%$/, { timeout: 30_000 });
  await expect(dialogs.message).toHaveText('Export cancelled');
});
