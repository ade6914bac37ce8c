import { readFileSync } from 'node:fs';
import { expect, test } from '@playwright/test';
import { SOFTWARE_SEGMENT_BUDGET as BUDGET } from '../frontend/src/view/interactiveResolution';
import { EditorPage } from './pages/editorPage';

type Probe = {
  bufferWidth: number;
  bufferHeight: number;
  pixelRatio: number;
  interacting: string;
  resizes: number;
  frames: number;
  cssWidth: number;
  cssHeight: number;
};

async function probe(editor: EditorPage): Promise<Probe> {
  return editor.viewport.evaluate((el) => {
    const d = el.dataset;
    const canvas = el.querySelector('canvas')!.getBoundingClientRect();
    return {
      bufferWidth: Number(d.bufferWidth),
      bufferHeight: Number(d.bufferHeight),
      pixelRatio: Number(d.pixelRatio),
      interacting: d.interacting ?? 'false',
      resizes: Number(d.resizes),
      frames: Number(d.frames),
      cssWidth: canvas.width,
      cssHeight: canvas.height,
    };
  });
}

/** One particle at (0, 0), solved and drawn, select tool. */
async function openWithParticle(editor: EditorPage): Promise<void> {
  await editor.open();
  await editor.clickWorld(0, 0);
  await editor.waitReady();
  await editor.page.keyboard.press('v');
}

/** Press on the (first) particle and move (held): the drag is in progress when this returns. */
async function startDrag(editor: EditorPage): Promise<void> {
  const [px, py] = (await editor.scene()).particles[0].position;
  const [x, y] = await editor.client(px, py);
  await editor.page.mouse.move(x, y);
  await editor.page.mouse.down();
  await editor.page.mouse.move(x + 40, y + 20, { steps: 6 });
}

test(
  'interactive resolution 1/2: a drag halves the drawing buffer, ' +
    'release draws at full size again; the canvas box never changes',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await openWithParticle(editor);
    await editor.scenePanel.choose('interactive resolution', '1/2');
    const rest = await probe(editor);
    expect(rest.pixelRatio).toBe(1);
    expect(rest.bufferWidth).toBe(Math.round(rest.cssWidth));
    expect(rest.bufferHeight).toBe(Math.round(rest.cssHeight));

    await startDrag(editor);
    await expect
      .poll(async () => (await probe(editor)).bufferWidth)
      .toBe(Math.floor(rest.bufferWidth / 2));
    const during = await probe(editor);
    expect(during.interacting).toBe('true');
    expect(during.pixelRatio).toBe(0.5);
    expect(during.bufferHeight).toBe(Math.floor(rest.bufferHeight / 2));
    // the CSS box (layout) is untouched and no resize went through the layout path
    expect([during.cssWidth, during.cssHeight]).toEqual([rest.cssWidth, rest.cssHeight]);
    expect(during.resizes).toBe(rest.resizes);
    // the streamlines are drawn simplified meanwhile (within a drawing-buffer pixel): fewer
    // segments than the sharp set
    const simplified = () =>
      editor.viewport.evaluate((el) => {
        const d = el.dataset;
        return (
          Number(d.lineTolerance) > 0 &&
          Number(d.drawnSegments) > 0 &&
          Number(d.drawnSegments) < Number(d.vertexCount) - Number(d.lineCount)
        );
      });
    await expect.poll(simplified).toBe(true);

    await page.mouse.up();
    await expect.poll(async () => (await probe(editor)).bufferWidth).toBe(rest.bufferWidth);
    await expect(editor.viewport).toHaveAttribute('data-line-tolerance', 'full');
    const after = await probe(editor);
    expect(after.interacting).toBe('false');
    expect(after.pixelRatio).toBe(1);
    expect(after.bufferHeight).toBe(rest.bufferHeight);
    expect([after.cssWidth, after.cssHeight]).toEqual([rest.cssWidth, rest.cssHeight]);
    expect(after.resizes).toBe(rest.resizes);
    expect(after.frames).toBeGreaterThan(during.frames);
    await editor.waitReady();
    await expect.poll(() => editor.probe('drawnSegments')).toBe(await editor.expectedSegments());
    expect(await editor.probe('drawnSegments')).toBeGreaterThan(0);
  },
);

test(
  'interactive resolution auto on SwiftShader keeps the buffer within 120 000 pixels while ' +
    'dragging; full never lowers it; the choice survives a reload',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await openWithParticle(editor);
    // auto is the default
    await expect(editor.scenePanel.field('interactive resolution').locator('select')).toHaveValue(
      'auto',
    );
    await expect(editor.viewport).toHaveAttribute('data-renderer', /swiftshader/i);
    const rest = await probe(editor);
    // else auto has nothing to do here
    expect(rest.bufferWidth * rest.bufferHeight).toBeGreaterThan(120_000);

    await startDrag(editor);
    await expect.poll(async () => (await probe(editor)).pixelRatio).toBeLessThan(1);
    const during = await probe(editor);
    expect(during.bufferWidth * during.bufferHeight).toBeLessThanOrEqual(120_000);
    expect(during.bufferWidth * during.bufferHeight).toBeGreaterThan(115_000);
    // the software compositor scales the smaller buffer up by nearest sampling, the cheap one
    const upscale = () =>
      editor.viewport.evaluate((el) => el.querySelector('canvas')!.style.imageRendering);
    expect(await upscale()).toBe('pixelated');
    await page.mouse.up();
    await expect.poll(async () => (await probe(editor)).bufferWidth).toBe(rest.bufferWidth);
    expect(await upscale()).toBe('');
    await editor.waitReady();

    await editor.scenePanel.choose('interactive resolution', 'full');
    const changes = Number(await editor.viewport.getAttribute('data-buffer-changes'));
    await startDrag(editor);
    await expect(editor.viewport).toHaveAttribute('data-interacting', 'true');
    const framesBefore = (await probe(editor)).frames;
    const [px, py] = (await editor.scene()).particles[0].position;
    const [x, y] = await editor.client(px, py);
    await page.mouse.move(x - 30, y - 30, { steps: 4 });
    await expect.poll(async () => (await probe(editor)).frames).toBeGreaterThan(framesBefore);
    expect((await probe(editor)).bufferWidth).toBe(rest.bufferWidth);
    await page.mouse.up();
    expect(Number(await editor.viewport.getAttribute('data-buffer-changes'))).toBe(changes);

    await page.reload();
    await page.waitForFunction(() => window.__jetfield !== undefined);
    await expect(editor.scenePanel.field('interactive resolution').locator('select')).toHaveValue(
      'full',
    );
    await expect(editor.viewport).toHaveAttribute('data-interactive-resolution', 'full');
  },
);

test(
  '3D: orbiting the camera draws at the interactive resolution and sharp again on release',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await editor.open();
    await editor.newScene(3);
    await page.keyboard.press('v'); // select tool: a press on empty canvas orbits
    await editor.scenePanel.choose('interactive resolution', '1/2');
    const rest = await probe(editor);
    const box = (await editor.canvas.boundingBox())!;
    // empty canvas, left button: OrbitControls rotates the camera
    await page.mouse.move(box.x + box.width * 0.8, box.y + box.height * 0.8);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.6, box.y + box.height * 0.7, { steps: 8 });
    await expect
      .poll(async () => (await probe(editor)).bufferWidth)
      .toBe(Math.floor(rest.bufferWidth / 2));
    expect((await probe(editor)).interacting).toBe('true');
    await page.mouse.up();
    await expect.poll(async () => (await probe(editor)).bufferWidth).toBe(rest.bufferWidth);
    expect((await probe(editor)).pixelRatio).toBe(1);
    expect((await probe(editor)).resizes).toBe(rest.resizes);
  },
);

test(
  'a pan over unchanged lines writes no segments: the simplified set is made while idle, ' +
    'the sharp one kept for the release',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await openWithParticle(editor);
    const builds = () => editor.viewport.evaluate((el) => Number(el.dataset.lineBuilds));
    // idle now: the set the next gesture draws is prepared within a second (requestIdleCallback)
    await expect(editor.viewport).toHaveAttribute('data-line-prepared', /\d/);
    const prepared = await editor.viewport.getAttribute('data-line-prepared');
    const before = await builds();
    const rest = await probe(editor);
    const sharpSegments = Number(await editor.viewport.getAttribute('data-drawn-segments'));
    const box = (await editor.canvas.boundingBox())!;
    // 2D: the right button pans the view
    await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.3);
    await page.mouse.down({ button: 'right' });
    await page.mouse.move(box.x + box.width * 0.4, box.y + box.height * 0.35, { steps: 8 });
    await expect.poll(async () => (await probe(editor)).bufferWidth).toBeLessThan(rest.bufferWidth);
    await expect(editor.viewport).not.toHaveAttribute('data-line-tolerance', 'full');
    await expect(editor.viewport).toHaveAttribute('data-line-tolerance', prepared!);
    expect(Number(await editor.viewport.getAttribute('data-drawn-segments'))).toBeLessThan(
      sharpSegments,
    );
    expect(await builds()).toBe(before);
    await page.mouse.up({ button: 'right' });
    await expect.poll(async () => (await probe(editor)).bufferWidth).toBe(rest.bufferWidth);
    await expect(editor.viewport).toHaveAttribute('data-line-tolerance', 'full');
    expect(await builds()).toBe(before);
  },
);

test(
  '3D tornado: a pan on SwiftShader draws every k-th streamline within the segment budget, ' +
    'and all of them sharp on release',
  async ({ page }) => {
    const tornado = readFileSync(new URL('../examples/tornado.json', import.meta.url), 'utf8');
    await page.addInitScript((text) => localStorage.setItem('jetfield.scene', text), tornado);
    const editor = new EditorPage(page);
    await editor.open();
    await editor.waitReady(60_000);
    // the budget is a software renderer's
    await expect(editor.viewport).toHaveAttribute('data-renderer', /swiftshader/i);
    await expect
      .poll(() => editor.probe('drawnSegments'), { timeout: 10_000 })
      .toBe(await editor.expectedSegments());
    const sharpSegments = await editor.probe('drawnSegments');
    expect(sharpSegments).toBeGreaterThan(4 * BUDGET); // the preset is far over the budget
    await expect(editor.viewport).toHaveAttribute('data-line-stride', '1');
    // the thinned set is made while idle, so the pan writes no segments
    await expect(editor.viewport).toHaveAttribute('data-line-prepared', /\d/);
    const builds = await editor.viewport.getAttribute('data-line-builds');
    const box = (await editor.canvas.boundingBox())!;
    const [px, py] = [box.x + box.width * 0.5, box.y + box.height * 0.15];
    await page.mouse.move(px, py);
    await page.mouse.down({ button: 'right' });
    await page.mouse.move(px + 40, py + 10, { steps: 8 });
    await expect(editor.viewport).not.toHaveAttribute('data-line-stride', '1');
    const stride = Number(await editor.viewport.getAttribute('data-line-stride'));
    const panSegments = await editor.probe('drawnSegments');
    expect(stride).toBeGreaterThan(1);
    expect(panSegments).toBeLessThanOrEqual(BUDGET);
    expect(await editor.viewport.getAttribute('data-line-builds')).toBe(builds);
    // lines 0, k, 2k...: a thinned set, not a few lines left over
    expect(panSegments).toBeGreaterThan(BUDGET / 4);
    // one draw call per layer on screen (on SwiftShader each costs the GPU process a fixed time):
    // the guides, the streamlines, and the glyphs' sigma discs, arrow heads, arrow shafts and dots
    expect(await editor.probe('drawCalls')).toBe(6);
    await page.mouse.up({ button: 'right' });
    await expect(editor.viewport).toHaveAttribute('data-line-stride', '1');
    await expect(editor.viewport).toHaveAttribute('data-line-tolerance', 'full');
    expect(await editor.probe('drawnSegments')).toBe(sharpSegments);
  },
);

/**
 * From now on, the drawing-buffer width of every frame the viewport draws (its data-frames probe
 * changes once a frame).
 */
async function recordFrameWidths(editor: EditorPage): Promise<() => Promise<number[]>> {
  await editor.viewport.evaluate((el) => {
    const widths: number[] = [];
    (window as unknown as { __frameWidths: number[] }).__frameWidths = widths;
    new MutationObserver((records) =>
      records.forEach(() => widths.push(Number(el.dataset.bufferWidth))),
    ).observe(el, {
      attributes: true,
      attributeFilter: ['data-frames'],
    });
  });
  return () =>
    editor.page.evaluate(() => [
      ...(window as unknown as { __frameWidths: number[] }).__frameWidths,
    ]);
}

test(
  'every frame of a gesture is drawn at the interactive resolution: ' +
    'from the press on the 3D gizmo, and a pan within the slop',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await editor.open();
    await editor.newScene(3);
    await editor.clickWorld(0.5, 0.5, 0);
    await editor.waitReady();
    await page.keyboard.press('v');
    await editor.clickWorld(0.5, 0.5, 0);
    await expect
      .poll(() => page.evaluate(() => window.__jetfield!.selection.particles.length))
      .toBe(1);
    await editor.waitReady();
    const rest = await probe(editor);
    // the gizmo's centre handle under the pointer (hover), then a drag of it
    const [cx, cy] = await editor.client(0.5, 0.5, 0);
    await page.mouse.move(cx + 1, cy + 1);
    await page.mouse.move(cx, cy);
    // the hover's frame (the handle lit, at rest) drawn before recording
    await editor.animationFrames(2);
    let widths = await recordFrameWidths(editor);
    await page.mouse.down();
    await page.mouse.move(cx + 60, cy - 30, { steps: 6 });
    await expect.poll(async () => (await widths()).length).toBeGreaterThan(1);
    const gizmoDrag = await widths();
    // the press lights the handle: that frame too is drawn smaller (it drew every segment sharp)
    expect(gizmoDrag.every((w) => w < rest.bufferWidth)).toBe(true);
    await page.mouse.up();
    await expect.poll(async () => (await probe(editor)).bufferWidth).toBe(rest.bufferWidth);
    expect((await editor.scene()).particles[0].position[0]).toBeGreaterThan(0.6);
    await editor.waitReady();

    // a pan that has not left the slop (3 px) yet moves the camera: drawn smaller as well
    const box = (await editor.canvas.boundingBox())!;
    const [px, py] = [box.x + box.width * 0.2, box.y + box.height * 0.8];
    await page.mouse.move(px, py);
    await editor.animationFrames(2);
    widths = await recordFrameWidths(editor);
    await page.mouse.down({ button: 'right' });
    await page.mouse.move(px + 2, py + 1, { steps: 2 });
    await expect.poll(async () => (await widths()).length).toBeGreaterThan(0);
    expect((await widths()).every((w) => w < rest.bufferWidth)).toBe(true);
    await page.mouse.up({ button: 'right' });
    await expect.poll(async () => (await probe(editor)).bufferWidth).toBe(rest.bufferWidth);
  },
);
