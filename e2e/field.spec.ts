import { expect, test } from '@playwright/test';
import { outputPath } from './outputDir';
import { EditorPage } from './pages/editorPage';
import { PanelSection } from './pages/panelSection';

const hookField = (editor: EditorPage) => editor.page.evaluate(() => window.__jetfield!.field);
const frames = async (editor: EditorPage) =>
  Number(await editor.viewport.getAttribute('data-frames'));

test(
  'arrows on a 2D grid follow the solved field, rebuilt per solve, as one InstancedMesh',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await editor.open();
    await editor.clickWorld(-1, 0);
    await editor.waitReady(30_000);
    await editor.scenePanel.check('arrows');
    await expect.poll(async () => (await hookField(editor)).arrows).toBeGreaterThan(100);
    await expect(editor.viewport).toHaveAttribute(
      'data-arrow-count',
      String((await hookField(editor)).arrows),
    );
    // the default particle pushes +x: the arrow nearest to it points right
    const near = await page.evaluate(() => {
      const hook = window.__jetfield!;
      let best: number[] | null = null;
      for (let k = 0; k < hook.field.arrows; k++) {
        const a = hook.arrow(k)!;
        if (!best || Math.hypot(a[0] + 1, a[1]) < Math.hypot(best[0] + 1, best[1])) best = a;
      }
      return best!;
    });
    expect(near[3]).toBeGreaterThan(0.5);
    expect(Math.abs(near[4])).toBeLessThan(0.5 * near[3]);
    await page.screenshot({ path: outputPath('screenshots', 'arrows-2d.png') });

    // moving the particle re-solves; the arrows are sampled again from the new solve
    const builds = (await hookField(editor)).arrowBuilds;
    const before = await page.evaluate(() => window.__jetfield!.arrow(0));
    await page.keyboard.press('v');
    await editor.dragWorld([-1, 0], [-2.5, -1.5]);
    await editor.waitReady(30_000);
    await expect.poll(async () => (await hookField(editor)).arrowBuilds).toBeGreaterThan(builds);
    expect(await page.evaluate(() => window.__jetfield!.arrow(0))).not.toEqual(before);

    await editor.scenePanel.check('arrows', false);
    await expect(editor.viewport).toHaveAttribute('data-arrow-count', '0');
  },
);

test('tracer dots move while on, and rendering stops when they are off', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(0, 0);
  await editor.waitReady(30_000);
  // idle: render on demand, no frames without changes (after the frame that draws the last
  // lines). Counted in the page's animation frames, which a render loop would draw in: thirty
  // (half a second at 60 Hz) pass without a frame
  await editor.animationFrames(2);
  const idle = await frames(editor);
  await editor.animationFrames(30);
  expect(await frames(editor)).toBe(idle);

  await editor.scenePanel.check('tracers');
  await expect(editor.viewport).toHaveAttribute('data-animating', 'true');
  await expect.poll(async () => (await hookField(editor)).tracers).toBe(300);
  await expect(editor.viewport).toHaveAttribute('data-tracer-count', '300');
  const a = await page.evaluate(() => window.__jetfield!.tracerPositions());
  const stepsA = (await hookField(editor)).tracerSteps;
  // a few animation frames (SwiftShader on a loaded machine may draw only ~10 per second)
  await expect
    .poll(async () => (await hookField(editor)).tracerSteps, { timeout: 15_000 })
    .toBeGreaterThan(stepsA + 8);
  const b = await page.evaluate(() => window.__jetfield!.tracerPositions());
  // a lone particle of sigma 0.5 moves the dots near it (far ones barely move; a few respawn)
  const moved = Array.from({ length: a.length / 2 }, (_, k) =>
    Math.hypot(a[2 * k] - b[2 * k], a[2 * k + 1] - b[2 * k + 1]),
  ).filter((d) => d > 1e-4).length;
  expect(moved).toBeGreaterThan(60);
  for (const x of b.filter((_, i) => i % 2 === 0)) expect(Math.abs(x)).toBeLessThanOrEqual(3);
  for (const y of b.filter((_, i) => i % 2 === 1)) expect(Math.abs(y)).toBeLessThanOrEqual(2);

  await editor.scenePanel.check('tracers', false);
  await expect(editor.viewport).toHaveAttribute('data-animating', 'false');
  await expect(editor.viewport).toHaveAttribute('data-tracer-count', '0');
  // the loop stops: after the frame already asked for, thirty animation frames draw nothing
  await editor.animationFrames(2);
  const stopped = await frames(editor);
  await editor.animationFrames(30);
  expect(await frames(editor)).toBe(stopped);
});

test(
  'the dashes move at rest by default, drawing frames but never re-solving or re-tracing; ' +
    'the Flow view toggle stops them and the view draws only on a change again',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await editor.open({ flowDefaults: true });
    await editor.clickWorld(0, 0);
    await editor.waitReady(30_000);
    await expect(editor.viewport).toHaveAttribute('data-flow-animating', 'true');
    // the one idle task of a finished revision: the next gesture's simplified lines
    await expect(editor.viewport).not.toHaveAttribute('data-line-prepared', '');
    const still = () =>
      page.evaluate(() => {
        const hook = window.__jetfield!;
        const root = document.querySelector<HTMLElement>('[data-testid=viewport]')!;
        const marked = window as unknown as { shownResult?: unknown };
        marked.shownResult ??= hook.lastResult;
        return {
          revision: hook.revision,
          shownRevision: hook.shownRevision,
          sameResult: marked.shownResult === hook.lastResult,
          lineBuilds: root.dataset.lineBuilds,
          state: document.getElementById('status')!.dataset.state,
        };
      });
    const before = await still();
    const phase = await editor.viewport.getAttribute('data-flow-phase');
    const drawn = await frames(editor);
    // frames drawn for the dashes (SwiftShader on a loaded machine may draw only a few per s)
    await expect.poll(() => frames(editor), { timeout: 15_000 }).toBeGreaterThan(drawn + 3);
    await expect
      .poll(() => editor.viewport.getAttribute('data-flow-phase'), { timeout: 15_000 })
      .not.toBe(phase);
    // the same revision, its lines drawn from the buffers built once: a uniform per frame
    expect(await still()).toEqual({ ...before, sameResult: true });

    const flow = new PanelSection(page, 'flow-view');
    await flow.check('animate dashes', false);
    await expect(editor.viewport).toHaveAttribute('data-flow-animating', 'false');
    await expect(editor.viewport).toHaveAttribute('data-flow-paused', 'off');
    // render on demand: after the frame already asked for, thirty frames draw nothing
    await editor.animationFrames(2);
    const stopped = await frames(editor);
    await editor.animationFrames(30);
    expect(await frames(editor)).toBe(stopped);
    expect(await still()).toEqual({ ...before, sameResult: true });
    // remembered: a reload keeps them still
    await page.reload();
    await editor.waitReady(30_000);
    await expect(editor.viewport).toHaveAttribute('data-flow-animating', 'false');
  },
);

test('a pointer that leaves the view leaves nothing hovered', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(0.5, 0.5);
  await editor.waitReady(30_000);
  const [x, y] = await editor.client(0.5, 0.5);
  await page.mouse.move(x + 2, y);
  await page.mouse.move(x, y);
  await expect(editor.viewport).toHaveAttribute('data-hovered', '0');
  // out over the side panel, straight from the particle (no move over empty canvas between)
  const panel = (await page.locator('#scene-panel').boundingBox())!;
  await page.mouse.move(panel.x + panel.width / 2, panel.y + 20);
  await expect(editor.viewport).toHaveAttribute('data-hovered', '');
});

test('a drag kept inside the box says so, and the message stays through the tracing', async ({
  page,
}) => {
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(2, 0);
  await editor.waitReady(30_000);
  await page.keyboard.press('v');
  // the box is x -3..3: a drag to x 3.5 (still on the canvas) ends on the face
  await editor.dragWorld([2, 0], [3.5, 0.5]);
  await expect.poll(async () => (await editor.scene()).particles[0].position[0]).toBe(3);
  // the drag's revisions trace and finish behind the warning
  await editor.waitReady(30_000);
  await expect(editor.status).toContainText('Kept inside the box');
  await expect(editor.status).toHaveAttribute('data-notice', 'warning');
  // dismissed: the result of the last revision
  await editor.status.getByRole('button', { name: 'Dismiss the message' }).click();
  await expect(editor.status).toContainText('streamlines');
  await expect(editor.status).toHaveAttribute('data-notice', '');
});

test(
  'grid snap: placing and dragging land on the grid; G toggles it and the help lists it',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await editor.open();
    await editor.scenePanel.check('grid snap');
    await editor.scenePanel.setNumber('snap step', 0.5);
    await expect
      .poll(() => page.evaluate(() => window.__jetfield!.snap))
      .toEqual({ enabled: true, step: 0.5 });
    await editor.clickWorld(-0.83, 0.37);
    await expect.poll(async () => (await editor.scene()).particles.length).toBe(1);
    expect((await editor.scene()).particles[0].position).toEqual([-1, 0.5]);
    await editor.waitReady(30_000);

    await page.keyboard.press('v');
    const undo = await page.evaluate(() => window.__jetfield!.undoCount);
    await editor.dragWorld([-1, 0.5], [0.62, -0.81]);
    await editor.waitReady(30_000);
    expect((await editor.scene()).particles[0].position).toEqual([0.5, -1]);
    expect(await page.evaluate(() => window.__jetfield!.undoCount)).toBe(undo + 1);

    await page.keyboard.press('g');
    await expect.poll(() => page.evaluate(() => window.__jetfield!.snap.enabled)).toBe(false);
    await expect(
      editor.scenePanel.field('grid snap').locator('input[type=checkbox]'),
    ).not.toBeChecked();
    await editor.dragWorld([0.5, -1], [0.62, -0.81]);
    await editor.waitReady(30_000);
    const [x, y] = (await editor.scene()).particles[0].position;
    expect(Math.abs(x - 0.62)).toBeLessThan(0.03);
    expect(Math.abs(y + 0.81)).toBeLessThan(0.03);

    await page.keyboard.press('?');
    await expect(page.getByRole('dialog', { name: 'Keyboard shortcuts' })).toContainText(
      'Grid snap',
    );
  },
);

test('3D: arrows lie on the movable slice plane; the gizmo snaps to the grid', async ({ page }) => {
  test.setTimeout(60_000);
  const editor = new EditorPage(page);
  await editor.open();
  await editor.newScene(3);
  await editor.clickWorld(0.5, 0.5, 0);
  await editor.waitReady(30_000);
  await editor.scenePanel.check('arrows');
  await expect.poll(async () => (await hookField(editor)).arrows).toBeGreaterThan(100);
  const zs = () =>
    page.evaluate(() =>
      Array.from(
        { length: window.__jetfield!.field.arrows },
        (_, k) => window.__jetfield!.arrow(k)![2],
      ),
    );
  expect(new Set(await zs())).toEqual(new Set([0]));
  await editor.scenePanel.setNumber('drawing plane z', 1);
  await expect.poll(async () => [...new Set(await zs())]).toEqual([1]);

  // snap, then drag the gizmo's centre handle: the particle lands on the 0.5 grid
  await editor.scenePanel.check('grid snap');
  await editor.scenePanel.setNumber('snap step', 0.5);
  await page.keyboard.press('v');
  await editor.clickWorld(0.5, 0.5, 0);
  await expect
    .poll(() => page.evaluate(() => window.__jetfield!.selection.particles.length))
    .toBe(1);
  const [cx, cy] = await editor.client(0.5, 0.5, 0);
  await page.mouse.move(cx + 1, cy + 1);
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx + 70, cy - 40, { steps: 6 });
  await page.mouse.up();
  await editor.waitReady(30_000);
  const p = (await editor.scene()).particles[0].position;
  expect(p[0]).toBeGreaterThan(0.6);
  for (const c of p) expect(Math.abs(c * 2 - Math.round(c * 2))).toBeLessThan(1e-9);
});
