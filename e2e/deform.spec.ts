import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { expect, type Locator, type Page, test } from '@playwright/test';
import { outputPath } from './outputDir';
import { EditorPage } from './pages/editorPage';

/** Generated files live with the run's output (test-results/ by default), never in ./data. */
const DIR = resolve(outputPath('deform-e2e'));
const FRAME = join(DIR, 'blob.npz');
const FRAME_VTI = join(DIR, 'blob.vti');
const FRAME_3D = join(DIR, 'blob3d.npz');

/**
 * A 2D frame written by jetsolve's own writer over the editor's default box [-3, 3] x [-2, 2]:
 * a density blob (peak 1, radius 0.3) at (-1.5, 0) on 96 x 64 cells and a still velocity.
 */
const WRITE_FRAME = `
import sys
import numpy as np
from jetsolve.formats.frame import Frame, write_npz_frame
from jetsolve.formats.frame_files import write_frame
lo, hi, shape = np.array([-3.0, -2.0]), np.array([3.0, 2.0]), (96, 64)
axes = [lo[k] + (np.arange(n) + 0.5) * (hi[k] - lo[k]) / n for k, n in enumerate(shape)]
x, y = np.meshgrid(*axes, indexing="ij")
density = np.exp(-((x + 1.5) ** 2 + y**2) / (2 * 0.3**2)).astype(np.float32)
velocity = np.zeros((*shape, 2), np.float32)
frame = Frame(lo, hi, velocity, {"density": density})
write_npz_frame(sys.argv[1], frame)
write_frame(sys.argv[2], frame)
`;

/** Reads a frame back with jetsolve: its arrays, grid and the density's centroid as JSON. */
const READ_FRAME = `
import json, sys
import numpy as np
from jetsolve.formats.frame_files import read_frame
frame = read_frame(sys.argv[1])
d = np.asarray(frame.scalars["density"], float)
x = frame.points()
w = d.ravel() / d.sum()
print(json.dumps({
    "scalars": sorted(frame.scalars), "velocity": frame.velocity is not None,
    "resolution": list(frame.resolution), "centroid": (w[:, None] * x).sum(0).tolist(),
}))
`;

/** A 3D frame over the tornado's box: a density blob at (0.3, 1, 0) on 32^3 cells. */
const WRITE_FRAME_3D = `
import sys
import numpy as np
from jetsolve.formats.frame import Frame, write_npz_frame
lo, hi, n = np.array([-3.0, -1.0, -3.0]), np.array([3.0, 5.0, 3.0]), 32
axes = [lo[k] + (np.arange(n) + 0.5) * (hi[k] - lo[k]) / n for k in range(3)]
x, y, z = np.meshgrid(*axes, indexing="ij")
density = np.exp(-((x - 0.3) ** 2 + (y - 1) ** 2 + z**2) / (2 * 0.4**2)).astype(np.float32)
write_npz_frame(sys.argv[1], Frame(lo, hi, None, {"density": density}))
`;

test.beforeAll(() => {
  mkdirSync(DIR, { recursive: true });
  execFileSync(resolve('.venv/bin/python'), ['-c', WRITE_FRAME, FRAME, FRAME_VTI], {
    stdio: 'inherit',
  });
  execFileSync(resolve('.venv/bin/python'), ['-c', WRITE_FRAME_3D, FRAME_3D], {
    stdio: 'inherit',
  });
});

/** The frame backdrop's panel and its probes. */
class FramePanelPage {
  readonly panel: Locator;

  constructor(readonly page: Page) {
    this.panel = page.getByTestId('frame-panel');
  }

  async load(file: string): Promise<void> {
    await this.panel.getByTestId('frame-file').setInputFiles(file);
    await expect(this.panel).toHaveAttribute('data-loaded', 'true');
  }

  async centroid(): Promise<number[]> {
    const text = (await this.panel.getAttribute('data-centroid')) ?? '';
    return text.split(',').map(Number);
  }

  async builds(): Promise<number> {
    return Number(await this.panel.getAttribute('data-builds'));
  }

  /** Wait for the full pass of the newest change (after the coarse one). */
  async rest(): Promise<void> {
    await expect(this.panel).toHaveAttribute('data-quality', 'full');
  }
}

test('a loaded frame is deformed live by the scene: T moves it, Before shows it as loaded', async ({
  page,
}) => {
  // the first solve compiles the server's kernels; a loaded machine draws few frames a second
  test.setTimeout(120_000);
  const editor = new EditorPage(page);
  await editor.open();
  // the default particle: momentum +x at (-1, 0)
  await editor.clickWorld(-1, 0);
  await editor.waitReady(30_000);

  const frame = new FramePanelPage(page);
  await frame.load(FRAME);
  await expect(editor.viewport).toHaveAttribute('data-backdrop', 'true');
  await frame.rest();
  await expect(frame.panel.getByTestId('frame-title')).toContainText('96 × 64, showing density');
  const atOne = await frame.centroid();
  expect(Number(await frame.panel.getAttribute('data-time'))).toBe(1);

  // T = 0: the frame as loaded
  await frame.panel.getByLabel('Edit time T', { exact: true }).fill('0');
  await expect(frame.panel).toHaveAttribute('data-time', '0');
  await frame.rest();
  const still = await frame.centroid();
  expect(Math.abs(still[0] + 1.5)).toBeLessThan(0.02);
  expect(Math.abs(still[1])).toBeLessThan(0.02);
  expect(Number(await frame.panel.getAttribute('data-max-displacement'))).toBe(0);
  expect(atOne[0]).toBeGreaterThan(still[0] + 0.05);

  // a longer T carries the blob further along +x, the mass kept
  const before = await frame.builds();
  await frame.panel.getByLabel('Edit time T', { exact: true }).fill('3');
  await expect(frame.panel).toHaveAttribute('data-time', '3');
  await frame.rest();
  expect(await frame.builds()).toBeGreaterThan(before);
  const far = await frame.centroid();
  expect(far[0]).toBeGreaterThan(atOne[0] + 0.05);
  expect(Math.abs(far[1])).toBeLessThan(0.05);
  expect(Math.abs(Number(await frame.panel.getAttribute('data-mass-change')))).toBeLessThan(0.02);
  expect(Number(await frame.panel.getAttribute('data-max-displacement'))).toBeGreaterThan(0.1);
  await expect(frame.panel.getByTestId('frame-diagnostics')).toContainText('Mass change');
  await page.screenshot({ path: outputPath('screenshots', 'deform-2d.png') });

  // Before: the frame as loaded; off again: deformed
  await frame.panel.getByLabel('Before (as loaded)').check();
  await expect(frame.panel).toHaveAttribute('data-before', 'true');
  const shown = await frame.centroid();
  expect(Math.abs(shown[0] + 1.5)).toBeLessThan(0.02);
  await frame.panel.getByLabel('Before (as loaded)').uncheck();
  await expect(frame.panel).toHaveAttribute('data-before', 'false');
  expect((await frame.centroid())[0]).toBeCloseTo(far[0], 6);

  // an edit of the scene deforms it again: the particle moved up turns the flow
  const edited = await frame.builds();
  await editor.tool('Select');
  await editor.dragWorld([-1, 0], [-1, 1]);
  await expect.poll(() => frame.builds(), { timeout: 15_000 }).toBeGreaterThan(edited);
  await frame.rest();

  await frame.panel.getByRole('button', { name: 'Remove frame' }).click();
  await expect(frame.panel).toHaveAttribute('data-loaded', 'false');
  await expect(editor.viewport).toHaveAttribute('data-backdrop', 'false');
});

test('the Export dialog exports the deformed frame through a job; jetsolve reads it back', async ({
  page,
}) => {
  test.setTimeout(180_000);
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(-1, 0);
  await editor.waitReady(30_000);
  const frame = new FramePanelPage(page);
  await frame.load(FRAME);
  await frame.panel.getByLabel('Edit time T', { exact: true }).fill('2');
  await expect(frame.panel).toHaveAttribute('data-time', '2');
  await frame.rest();
  const preview = await frame.centroid();

  await page
    .getByRole('navigation', { name: 'Presets and files' })
    .getByRole('button', { name: 'Export', exact: true })
    .click();
  const dialog = page.getByTestId('export-dialog');
  const section = dialog.getByTestId('frame-export');
  await expect(section.getByTestId('frame-export-summary')).toContainText('blob.npz');
  await expect(section.getByTestId('frame-export-summary')).toContainText('T = 2');
  const download = page.waitForEvent('download', { timeout: 150_000 });
  await section.getByRole('button', { name: 'Export deformed frame' }).click();
  await expect(section.getByTestId('frame-export-progress')).toBeVisible();
  const file = await download;
  expect(file.suggestedFilename()).toBe('blob-deformed.npz');
  const saved = join(DIR, 'blob-deformed.npz');
  await file.saveAs(saved);
  await expect(section.getByTestId('frame-export-progress')).toHaveAttribute('data-status', 'done');
  const report = section.getByTestId('frame-export-report');
  await expect(report).toContainText('Mass change (density)');
  await expect(report).toContainText('det Q');
  await expect(report).toContainText('Largest displacement');

  const read = JSON.parse(
    execFileSync(resolve('.venv/bin/python'), ['-c', READ_FRAME, saved], { encoding: 'utf8' }),
  ) as { scalars: string[]; velocity: boolean; resolution: number[]; centroid: number[] };
  expect(read).toMatchObject({ scalars: ['density'], velocity: true, resolution: [96, 64] });
  // the server's deform (cubic, RK4) and the editor's preview (bilinear, RK2) agree on the move
  expect(read.centroid[0]).toBeGreaterThan(-1.5 + 0.1);
  expect(Math.abs(read.centroid[0] - preview[0])).toBeLessThan(0.1);
  expect(Math.abs(read.centroid[1] - preview[1])).toBeLessThan(0.1);
});

test('a VTI frame is read back through the server and deformed like the NPZ one', async ({
  page,
}) => {
  test.setTimeout(120_000);
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(-1, 0);
  await editor.waitReady(30_000);
  const frame = new FramePanelPage(page);
  await frame.load(FRAME_VTI);
  await expect(frame.panel.getByTestId('frame-title')).toContainText('blob.vti: 2D 96 × 64');
  await frame.panel.getByLabel('Edit time T', { exact: true }).fill('0');
  await expect(frame.panel).toHaveAttribute('data-time', '0');
  await frame.rest();
  const still = await frame.centroid();
  expect(Math.abs(still[0] + 1.5)).toBeLessThan(0.03);
  await frame.panel.getByLabel('Edit time T', { exact: true }).fill('2');
  await expect(frame.panel).toHaveAttribute('data-time', '2');
  await frame.rest();
  expect((await frame.centroid())[0]).toBeGreaterThan(still[0] + 0.1);
});

test('3D: a frame drawn as points is moved by the tornado over T, mass kept', async ({ page }) => {
  test.setTimeout(120_000);
  const tornado = readFileSync(new URL('../examples/tornado.json', import.meta.url), 'utf8');
  await page.addInitScript((text) => localStorage.setItem('jetfield.scene', text), tornado);
  const editor = new EditorPage(page);
  await editor.open();
  await editor.waitReady(60_000);
  const frame = new FramePanelPage(page);
  await frame.load(FRAME_3D);
  await expect(editor.viewport).toHaveAttribute('data-backdrop', 'true');
  await expect(frame.panel.getByTestId('frame-title')).toContainText('3D 32 × 32 × 32');
  await frame.panel.getByLabel('Edit time T', { exact: true }).fill('0');
  await expect(frame.panel).toHaveAttribute('data-time', '0');
  await frame.rest();
  const still = await frame.centroid();
  expect(still).toHaveLength(3);
  await frame.panel.getByLabel('Edit time T', { exact: true }).fill('1');
  await expect(frame.panel).toHaveAttribute('data-time', '1');
  await frame.rest();
  const moved = await frame.centroid();
  expect(Math.hypot(...moved.map((x, i) => x - still[i]))).toBeGreaterThan(0.1);
  expect(Math.abs(Number(await frame.panel.getAttribute('data-mass-change')))).toBeLessThan(0.05);
  await page.screenshot({ path: outputPath('screenshots', 'deform-3d.png') });
});
