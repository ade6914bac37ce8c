/**
 * A projected plume in the editor (#20): a smooth synthetic 2D plume (a rising column whose head
 * rolls up into a vortex pair, made here: no network, no simulation) goes through the Project
 * dialog onto 1,024 particles and opens in the editor, where the glyphs thin to small dots and
 * the streamlines show the flow. The screenshot is the "projected plume" reference.
 */
import { execFileSync } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { expect, test } from '@playwright/test';
import { outputPath } from './outputDir';
import { DialogsPage } from './pages/dialogs';
import { EditorPage } from './pages/editorPage';

const DIR = resolve(outputPath('projected-plume-e2e'));
const PLUME = join(DIR, 'plume.npz');

/**
 * A 64² plume in a 100-unit box from a stream function (u = dpsi/dy, v = -dpsi/dx, so the
 * samples are divergence-free up to the differences): a Gaussian column rising from the floor
 * that draws the still air in from the sides as it goes up, fading at the head, and two
 * counter-rotating Gaussian vortices at the head.
 */
const WRITE_PLUME = `
import math, sys
import numpy as np
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.npz import write_npz
n, side = 64, 100.0
h = side / n
c = (np.arange(n) + 0.5) * h
x, y = np.meshgrid(c, c, indexing="ij")
width, head = 7.0, 62.0
erf = np.vectorize(math.erf)
taper = 0.5 * (1 - np.tanh((y - head) / 8.0))
flux = width * math.sqrt(math.pi) / 2 + 0.08 * y  # grows with height: the ambient is drawn in
psi = -flux * erf((x - 50) / width) * taper
for x0, turn in ((36.0, 1.0), (64.0, -1.0)):
    psi += turn * 12.0 * np.exp(-((x - x0) ** 2 + (y - head) ** 2) / (2 * 9.0**2))
dpsi_dx, dpsi_dy = np.gradient(psi, h, h)
write_npz(sys.argv[1], ExportGrid(np.stack([dpsi_dy, -dpsi_dx], -1), [0, 0], [side, side]))
`;

test.beforeAll(() => {
  mkdirSync(DIR, { recursive: true });
  execFileSync(resolve('.venv/bin/python'), ['-c', WRITE_PLUME, PLUME], { stdio: 'inherit' });
});

const probe = (editor: EditorPage, name: string) =>
  editor.viewport.evaluate((el, key) => Number(el.dataset[key] ?? 'NaN'), name);

test('a projected plume opens in the editor with thinned glyphs and readable lines', async ({
  page,
}) => {
  test.setTimeout(240_000);
  const pageErrors: string[] = [];
  page.on('pageerror', (error) => pageErrors.push(error.message));
  const editor = new EditorPage(page);
  await editor.open();
  const dialogs = new DialogsPage(page);
  await dialogs.dismissGallery();

  await page
    .getByRole('navigation', { name: 'Presets and files' })
    .getByRole('button', { name: 'Project field', exact: true })
    .click();
  const dialog = page.getByTestId('project-dialog');
  await dialog.getByTestId('project-file').setInputFiles(PLUME);
  await expect(dialog.getByTestId('project-preview')).toBeVisible();
  await dialog.getByRole('textbox', { name: 'Particles' }).fill('1024');
  await dialog.getByRole('button', { name: 'Project', exact: true }).click();
  await expect(dialog.getByTestId('project-progress-text')).toHaveText(/^Done in /, {
    timeout: 200_000,
  });
  await dialog.getByRole('button', { name: 'Open in editor' }).click();
  await expect(dialog).toBeHidden();
  await expect(dialogs.message).toHaveText('Opened the projection of plume.npz');

  await expect(editor.viewport).toHaveAttribute('data-particle-count', '1024');
  const scene = await editor.scene();
  expect(scene.bounds).toEqual({ min: [0, 0], max: [100, 100] });
  // thinned: 1,024 small dots, no sigma disc or momentum arrow hides the lines
  await expect.poll(() => probe(editor, 'glyphDots')).toBe(1024);
  expect(await probe(editor, 'glyphBodies')).toBe(0);
  expect(await probe(editor, 'glyphArrows')).toBe(0);
  await editor.waitReady(60_000);
  await expect.poll(() => probe(editor, 'lineCount'), { timeout: 60_000 }).toBeGreaterThan(20);
  await expect.poll(() => probe(editor, 'drawnSegments')).toBeGreaterThan(500);
  await page.screenshot({ path: outputPath('screenshots', 'projected-plume-2d.png') });
  expect(pageErrors).toEqual([]);
});
