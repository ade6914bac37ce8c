import { execFileSync } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { expect, type Locator, type Page, test } from '@playwright/test';
import { outputPath } from './outputDir';
import { DialogsPage } from './pages/dialogs';
import { EditorPage } from './pages/editorPage';

/** Generated files live with the run's output (test-results/ by default), never in ./data. */
const DIR = resolve(outputPath('projection-e2e'));
const VORTEX = join(DIR, 'vortex.npz');

/**
 * A 32² NPZ written by jetsolve's own writer: a 1-jet vortex plus the source 0.2 (x, y), whose
 * finite-difference divergence is 0.4 (exact on a linear field) plus the vortex's small FD error.
 */
const WRITE_VORTEX = `
import sys
from jetsolve import GridSpec, JetField, sample_velocity
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.npz import write_npz
n = 32
grid = GridSpec((n, n), [-1, -1], [1, 1])
vortex = JetField([[0.0, 0.0]], [[0.0, 0.0]], [[[0, -1], [1, 0]]], 0.5)
v = sample_velocity(vortex, grid) + 0.2 * grid.points().reshape(n, n, 2)
write_npz(sys.argv[1], ExportGrid(v, [-1, -1], [1, 1]))
`;

const SWIRL = join(DIR, 'swirl3d.npz');

/** A 12 × 10 × 8 NPZ of a divergence-free swirl whose fit error differs along every axis. */
const WRITE_SWIRL = `
import sys
import numpy as np
from jetsolve.formats.grid import ExportGrid
from jetsolve.formats.npz import write_npz
axes = [(np.arange(n) + 0.5) / n * 2 - 1 for n in (12, 10, 8)]
x, y, z = np.meshgrid(*axes, indexing="ij")
v = np.stack([-y + 0.3 * np.sin(3 * z), x, 0.2 * np.cos(2 * x)], -1)
write_npz(sys.argv[1], ExportGrid(v, [-1, -1, -1], [1, 1, 1]))
`;

test.beforeAll(() => {
  mkdirSync(DIR, { recursive: true });
  execFileSync(resolve('.venv/bin/python'), ['-c', WRITE_VORTEX, VORTEX], { stdio: 'inherit' });
  execFileSync(resolve('.venv/bin/python'), ['-c', WRITE_SWIRL, SWIRL], { stdio: 'inherit' });
});

/** The "Project a field" dialog. */
class ProjectPage {
  readonly dialog: Locator;
  readonly progressText: Locator;
  readonly error: Locator;

  constructor(readonly page: Page) {
    this.dialog = page.getByTestId('project-dialog');
    this.progressText = this.dialog.getByTestId('project-progress-text');
    this.error = this.dialog.getByTestId('project-error');
  }

  async open(): Promise<void> {
    await this.page
      .getByRole('navigation', { name: 'Presets and files' })
      .getByRole('button', { name: 'Project field', exact: true })
      .click();
    await expect(this.dialog).toBeVisible();
  }

  async importFile(
    file: string | { name: string; mimeType: string; buffer: Buffer },
  ): Promise<void> {
    await this.dialog.getByTestId('project-file').setInputFiles(file);
  }

  /** The value cell of a preview row. */
  previewValue(label: string): Locator {
    return this.dialog
      .getByTestId('project-preview-table')
      .locator('dt', { hasText: label })
      .locator('xpath=following-sibling::dd[1]');
  }

  reportRow(label: string): Locator {
    return this.dialog
      .getByTestId('project-report')
      .locator('tbody tr')
      .filter({ has: this.page.locator('th', { hasText: label }) });
  }
}

async function openEditor(page: Page) {
  const editor = new EditorPage(page);
  await editor.open();
  const dialogs = new DialogsPage(page);
  await dialogs.dismissGallery();
  return { editor, dialogs, project: new ProjectPage(page) };
}

/** The Project dialog with `file` imported (its grid checked), and the page's errors from now. */
async function dialogWithField(page: Page, file: string, grid: string) {
  const pageErrors: string[] = [];
  page.on('pageerror', (error) => pageErrors.push(error.message));
  const { project } = await openEditor(page);
  await project.open();
  await project.importFile(file);
  await expect(project.previewValue('Grid')).toHaveText(grid);
  return { project, pageErrors };
}

test(
  'import an NPZ, see its preview and divergence, project it, read the report, ' +
    'cancel a second run, open the result',
  async ({ page }) => {
    test.setTimeout(240_000);
    const pageErrors: string[] = [];
    page.on('pageerror', (error) => pageErrors.push(error.message));
    const { dialogs, project } = await openEditor(page);
    const undoBefore = await page.evaluate(() => window.__jetfield!.undoCount);
    await project.open();
    await project.importFile(VORTEX);

    // preview: grid, speeds, the measured divergence (0.4 from the source part), a slice
    // with streamlines
    await expect(project.dialog.getByTestId('project-preview')).toBeVisible();
    await expect(project.previewValue('Grid')).toHaveText('32 × 32 (2D, npz)');
    const meanDiv = Number(
      await project.previewValue('mean |div u| (finite differences)').textContent(),
    );
    expect(meanDiv).toBeGreaterThan(0.38);
    expect(meanDiv).toBeLessThan(0.45);
    const slice = project.dialog.getByTestId('project-preview-slice-canvas');
    await expect(slice).toHaveAttribute('data-width', '32');
    expect(Number(await slice.getAttribute('data-lines'))).toBeGreaterThan(5);
    await project.dialog.getByLabel('Show').selectOption('divergence');
    await expect(project.dialog.getByTestId('project-preview-slice-caption')).toContainText(
      'div u (finite differences)',
    );

    // a bad option is named next to the form and blocks the run
    await project.dialog.getByRole('textbox', { name: 'Particles' }).fill('-3');
    await expect(project.dialog.getByTestId('project-form-error')).toContainText(
      'Particles must be a whole number',
    );
    await expect(
      project.dialog.getByRole('button', { name: 'Project', exact: true }),
    ).toBeDisabled();

    // the fit: grid layout, 49 particles, automatic sigma
    await project.dialog.getByRole('textbox', { name: 'Particles' }).fill('49');
    await project.dialog.getByRole('button', { name: 'Project', exact: true }).click();
    await expect(project.progressText).toHaveText(/^Done in /, { timeout: 150_000 });
    await expect(project.dialog.getByLabel('Projection progress')).toHaveJSProperty('value', 1);

    const results = project.dialog.getByTestId('project-results');
    await expect(results).toBeVisible();
    // the verdict and the comparison at the .jetz file's real bytes
    await expect(project.dialog.getByTestId('project-verdict')).toContainText(
      'the particle field is exactly divergence-free and editable.',
    );
    await expect(project.dialog.getByTestId('project-storage')).toContainText(
      'against the 8,192 bytes of raw float32 samples',
    );
    const comparison = project.dialog.getByTestId('project-comparison');
    await expect(comparison.locator('thead th')).toHaveText([
      'Measure',
      'Particles (.jetz)',
      'Linear resample',
      'Cubic resample',
      'zfp',
    ]);
    const comparedL2 = comparison
      .locator('tbody tr')
      .filter({ has: page.locator('th', { hasText: 'Relative L2 error' }) })
      .locator('td');
    await expect(comparedL2).toHaveCount(4);
    // the download is the .jetz file the report measured: jetsolve reads it back
    const download = page.waitForEvent('download');
    await project.dialog.getByRole('button', { name: 'Download .jetz' }).click();
    const saved = join(DIR, 'vortex.jetz');
    await (await download).saveAs(saved);
    expect((await download).suggestedFilename()).toBe('vortex.jetz');
    const count = execFileSync(resolve('.venv/bin/python'), [
      '-c',
      'import sys; from jetsolve import read_jetz; print(read_jetz(sys.argv[1]).count)',
      saved,
    ])
      .toString()
      .trim();
    expect(count).toBe('49');
    const l2 = project.reportRow('Relative L2 error').locator('td');
    await expect(l2).toHaveCount(2);
    for (const cell of await l2.all()) expect(Number(await cell.textContent())).toBeGreaterThan(0);
    await expect(project.reportRow('Representation').locator('td').first()).toHaveText(
      '49 particles (order 0)',
    );
    await expect(project.reportRow('max |div u| out, analytic')).toBeVisible();
    await expect(project.reportRow('Compression ratio').locator('td').first()).toHaveText(/ : 1$/);
    await expect(project.reportRow('Storage (.jetz file)')).toBeVisible();

    // a ratio sizes the file instead of the particle count
    await project.dialog.getByRole('combobox', { name: 'Ratio', exact: true }).selectOption('30');
    await expect(project.dialog.getByTestId('project-summary')).toContainText(
      'a .jetz file of about 273 bytes (30 : 1 of the 8,192 bytes of raw float32 samples',
    );
    await expect(project.dialog.getByRole('textbox', { name: 'Particles' })).toBeDisabled();
    await project.dialog.getByRole('combobox', { name: 'Ratio', exact: true }).selectOption('off');

    const chart = project.dialog.getByTestId('project-sweep');
    await expect(chart).toHaveAttribute('data-points', /^\d+$/);
    expect(Number(await chart.getAttribute('data-points'))).toBeGreaterThanOrEqual(3);
    expect(Number(await chart.getAttribute('data-chosen'))).toBeGreaterThan(0);
    await expect(chart.locator('.uplot canvas')).toBeVisible();
    await expect(chart.locator('.u-legend')).toContainText('held-out error');
    await expect(chart.locator('.u-legend')).toContainText('condition');
    const heat = project.dialog.getByTestId('project-error-slice-canvas');
    await expect(heat).toHaveAttribute('data-width', '32');
    expect(Number(await heat.getAttribute('data-max'))).toBeGreaterThan(0);
    // a 2D field is its one slice: no axis or index to choose
    await expect(project.dialog.getByLabel('Error slice axis')).toBeHidden();
    await expect(project.dialog.getByLabel('Error slice index')).toBeHidden();

    // a second, slow run (adaptive, 1-jets) is cancelled; the first result stays
    await project.dialog.getByLabel('Layout').selectOption('adaptive');
    await project.dialog.getByRole('textbox', { name: 'Particles' }).fill('300');
    await project.dialog.getByLabel('Order').selectOption('1');
    await project.dialog.getByRole('button', { name: 'Project', exact: true }).click();
    await expect(project.progressText).toHaveText(/^Running: \d+%/, { timeout: 30_000 });
    await project.dialog.getByRole('button', { name: 'Cancel projection' }).click();
    await expect(project.progressText).toHaveText(/^Cancelled at \d+%$/, { timeout: 90_000 });
    await expect(dialogs.message).toHaveText('Projection cancelled');

    // open the first result: one undoable scene load of 49 free particles
    await project.dialog.getByRole('button', { name: 'Open in editor' }).click();
    await expect(project.dialog).toBeHidden();
    await expect(dialogs.message).toHaveText('Opened the projection of vortex.npz');
    await expect
      .poll(() => page.evaluate(() => window.__jetfield!.scene.particles.length))
      .toBe(49);
    const scene = await page.evaluate(() => window.__jetfield!.scene);
    expect(scene.dim).toBe(2);
    expect(scene.bounds).toEqual({ min: [-1, -1], max: [1, 1] });
    const momenta = scene.particles.map((p) => p.momentum);
    expect(momenta.every((m) => Array.isArray(m) && m.length === 2)).toBe(true);
    expect(await page.evaluate(() => window.__jetfield!.undoCount)).toBe(undoBefore + 1);
    expect(pageErrors).toEqual([]);
  },
);

test('a ratio fits the .jetz file to the bytes asked, the server choosing count and order', async ({
  page,
}) => {
  test.setTimeout(180_000);
  const { project, pageErrors } = await dialogWithField(page, VORTEX, '32 × 32 (2D, npz)');
  await project.dialog.getByRole('combobox', { name: 'Ratio', exact: true }).selectOption('10');
  await expect(project.dialog.getByLabel('Order')).toBeDisabled();
  await project.dialog.getByRole('button', { name: 'Project', exact: true }).click();
  await expect(project.progressText).toHaveText(/^Done in /, { timeout: 150_000 });

  // the file the server wrote is 10 : 1 of the raw samples, within the fit's 5 % tolerance
  const storage = project.dialog.getByTestId('project-storage');
  await expect(storage).toContainText(
    'against the 8,192 bytes of raw float32 samples (asked 10 : 1)',
  );
  const achieved = Number(/ ([\d.]+) : 1 against/.exec((await storage.textContent()) ?? '')![1]);
  expect(achieved).toBeGreaterThan(9.5);
  expect(achieved).toBeLessThan(10.5);
  await expect(project.reportRow('Representation').locator('td').first()).toHaveText(
    /^\d+ particles? \(order [01]\)$/,
  );
  expect(pageErrors).toEqual([]);
});

test('the error heatmap of a 3D fit is cut on any axis and index in the browser', async ({
  page,
}) => {
  test.setTimeout(180_000);
  const { project, pageErrors } = await dialogWithField(page, SWIRL, '12 × 10 × 8 (3D, npz)');
  await project.dialog.getByRole('textbox', { name: 'Particles' }).fill('27');
  await project.dialog.getByRole('button', { name: 'Project', exact: true }).click();
  await expect(project.progressText).toHaveText(/^Done in /, { timeout: 150_000 });

  const figure = project.dialog.getByTestId('project-error-slice');
  const heat = project.dialog.getByTestId('project-error-slice-canvas');
  const where = project.dialog.getByTestId('project-error-where');
  const axis = project.dialog.getByLabel('Error slice axis');
  const index = project.dialog.getByLabel('Error slice index');
  const pixels = () => heat.evaluate((c: HTMLCanvasElement) => c.toDataURL());
  // first the middle z slice, as before, x to the right and y up
  await expect(axis).toHaveValue('z');
  await expect(figure).toHaveAttribute('data-index', '4');
  await expect(where).toHaveText('z = 0.125 (index 4 of 8)');
  await expect(heat).toHaveAttribute('data-width', '12');
  await expect(heat).toHaveAttribute('data-height', '10');
  const middleZ = await pixels();

  // slicing asks the server nothing: the report holds the whole volume
  const requests: string[] = [];
  page.on('request', (request) => requests.push(request.url()));
  await index.fill('0');
  await expect(figure).toHaveAttribute('data-index', '0');
  await expect(where).toHaveText('z = -0.875 (index 0 of 8)');
  const bottomZ = await pixels();
  expect(bottomZ).not.toBe(middleZ);

  await axis.selectOption('x');
  await expect(figure).toHaveAttribute('data-axis', 'x');
  await expect(where).toHaveText('x = 0.0833 (index 6 of 12)');
  await expect(heat).toHaveAttribute('data-width', '10');
  await expect(heat).toHaveAttribute('data-height', '8');
  await expect(project.dialog.getByTestId('project-error-slice-caption')).toContainText(
    'y → right, z → up',
  );
  const middleX = await pixels();
  await index.fill('11');
  await expect(where).toHaveText('x = 0.917 (index 11 of 12)');
  expect(await pixels()).not.toBe(middleX);

  await axis.selectOption('y');
  await expect(where).toHaveText('y = 0.100 (index 5 of 10)');
  await expect(heat).toHaveAttribute('data-width', '12');
  await expect(heat).toHaveAttribute('data-height', '8');
  await figure.locator('xpath=..').screenshot({
    path: outputPath('screenshots', 'projection-error-slice-3d.png'),
  });
  expect(requests).toEqual([]);
  expect(pageErrors).toEqual([]);
});

test(
  'a file that is not what its extension says is refused in the dialog with the reason',
  async ({ page }) => {
    const { project } = await openEditor(page);
    await project.open();
    await project.importFile({
      name: 'broken.npz',
      mimeType: 'application/octet-stream',
      buffer: Buffer.from('not a zip archive'),
    });
    await expect(project.error).toHaveText(
      'broken.npz was not imported: server error 422: cannot read the body as npz (NumPy ' +
        "archive): not an NPZ file (a zip archive starts with 'PK')",
    );
    await expect(project.dialog.getByTestId('project-preview')).toBeHidden();
  },
);

/** A 3 × 3 lattice of 0-jets in a .jetz file, written by jetsolve's own writer. */
const WRITE_LATTICE_JETZ = `
import sys
from jetsolve import JetzParticles, write_jetz
from jetsolve.formats.jetz import Lattice
momenta = [[0.1 * i, -0.05 * i] for i in range(9)]
lattice = Lattice(origin=[-1.0, -1.0], spacing=[1.0, 1.0], shape=[3, 3])
bounds = {"min": [-2, -2], "max": [2, 2]}
write_jetz(sys.argv[1], JetzParticles(momenta, 0.0, 0.4, lattice=lattice,
           metadata={"bounds": bounds}))
`;

test('a .jetz file opens through Import as free particles; a damaged one is refused', async ({
  page,
}) => {
  const { dialogs } = await openEditor(page);
  const file = join(DIR, 'lattice.jetz');
  execFileSync(resolve('.venv/bin/python'), ['-c', WRITE_LATTICE_JETZ, file], {
    stdio: 'inherit',
  });
  const undoBefore = await page.evaluate(() => window.__jetfield!.undoCount);
  await page.getByTestId('import-file').setInputFiles(file);
  await expect(dialogs.message).toHaveText('Opened file lattice.jetz');
  const scene = await page.evaluate(() => window.__jetfield!.scene);
  expect(scene.particles).toHaveLength(9);
  expect(scene.bounds).toEqual({ min: [-2, -2], max: [2, 2] });
  expect(scene.particles[4].momentum?.[0]).toBeCloseTo(0.4, 6);
  expect(await page.evaluate(() => window.__jetfield!.undoCount)).toBe(undoBefore + 1);

  await dialogs.importFile({
    name: 'broken.jetz',
    mimeType: 'application/octet-stream',
    buffer: Buffer.from('not a zip archive'),
  });
  await expect(dialogs.message).toHaveText(
    'broken.jetz was not opened: server error 422: cannot read the .jetz file: not a .jetz ' +
      'file: not a zip archive (at /body)',
  );
  expect((await page.evaluate(() => window.__jetfield!.scene)).particles).toHaveLength(9);
});
