import { readFileSync } from 'node:fs';
import { expect, test } from '@playwright/test';
import { outputPath } from './outputDir';
import { EditorPage } from './pages/editorPage';

const example = (name: string) =>
  JSON.parse(readFileSync(new URL(`../examples/${name}.json`, import.meta.url), 'utf8'));
const withoutId = (e: Record<string, unknown>) =>
  Object.fromEntries(Object.entries(e).filter(([k]) => k !== 'id'));

async function expectDrawn(editor: EditorPage): Promise<void> {
  expect(await editor.probe('lineCount')).toBeGreaterThan(0);
  await expect.poll(() => editor.probe('drawnSegments')).toBe(await editor.expectedSegments());
  expect(await editor.probe('drawnSegments')).toBeGreaterThan(0);
}

test(
  'the thesis tornado is built from the UI alone: ' +
    'a helix of 1-jets with sigma start → end and an Rz spin',
  async ({ page }) => {
    test.setTimeout(120_000);
    const editor = new EditorPage(page);
    await editor.open();
    await editor.newScene(3);
    const g = editor.generators;
    await g.choose('generator', 'helix');
    await g.choose('order', '1-jet');
    await g.setNumber('radius', 0.5);
    await g.setNumber('pitch', 1.5);
    await g.setNumber('turns', 2);
    await g.choose('by', 'count');
    await g.setNumber('count', 8);
    await g.check('start → end');
    await g.setNumber('sigma start', 0.4);
    await g.setNumber('sigma end', 1.1);
    await g.choose('frame', 'Frenet');
    await g.choose('gradient mode', 'relative (local frame)');
    await g.setNumber('weight Rz', 2);
    await g.button('Add helix');
    await editor.waitReady(60_000);

    const scene = await editor.scene();
    expect(scene.dim).toBe(3);
    expect(scene.elements).toHaveLength(1);
    expect(withoutId(scene.elements[0] as never)).toEqual(
      withoutId(example('tornado').elements[0]),
    );
    const solve = (await editor.lastSolve())!;
    expect(solve.report.particles).toBe(8);
    expect(solve.report.constrained).toBe(8);
    expect(solve.report.residual as number).toBeLessThan(1e-6);
    expect(await editor.maxDivergence()).toBeLessThan(1e-6);
    await expectDrawn(editor);
    // the solved helix particles are drawn as glyphs
    expect(Number(await editor.viewport.getAttribute('data-generated-count'))).toBe(8);
    await page.screenshot({ path: outputPath('screenshots', 'tornado-3d.png') });

    // the local frames of the helix particles, on demand
    await editor.scenePanel.check('show frames');
    await expect(editor.viewport).toHaveAttribute('data-frame-count', '8');
    await editor.scenePanel.check('show frames', false);
    await expect(editor.viewport).toHaveAttribute('data-frame-count', '0');
  },
);

test(
  'the twisting curve is built from the UI alone: control points clicked, 1-jets with an Rx twist',
  async ({ page }) => {
    test.setTimeout(120_000);
    const editor = new EditorPage(page);
    await editor.open();
    await editor.newScene(3);
    const g = editor.generators;
    await g.choose('generator', 'curve');
    await g.choose('order', '1-jet');
    await g.choose('by', 'spacing');
    await g.setNumber('spacing', 0.5);
    await g.setNumber('sigma start', 0.5);
    await g.choose('gradient mode', 'relative (local frame)');
    await g.setNumber('weight Rx', 2);
    await g.button('Draw curve (C)');
    const points: [number, number][] = [[-2.5, 0], [-1, 1], [0.5, -0.5], [2.5, 0.5]];
    for (const [x, y] of points) await editor.clickWorld(x, y, 0);
    await page.keyboard.press('Enter');
    await editor.waitReady(60_000);

    const scene = await editor.scene();
    expect(scene.elements).toHaveLength(1);
    const curve = scene.elements[0] as unknown as Record<string, unknown> & {
      controlPoints: number[][];
    };
    const want = example('curve-twist').elements[0];
    const keys = 'type order spline closed sampling sigma speed frame gradient'.split(' ');
    for (const key of keys) expect(curve[key]).toEqual(want[key]);
    expect(curve.controlPoints).toHaveLength(4);
    curve.controlPoints.forEach((p, i) => {
      expect(Math.abs(p[0] - points[i][0])).toBeLessThan(0.03);
      expect(Math.abs(p[1] - points[i][1])).toBeLessThan(0.03);
      expect(p[2]).toBe(0);
    });
    const solve = (await editor.lastSolve())!;
    expect(solve.report.particles).toBeGreaterThanOrEqual(10);
    expect(solve.report.constrained).toBe(solve.report.particles);
    expect(solve.report.residual as number).toBeLessThan(1e-6);
    await expectDrawn(editor);
  },
);

test(
  'a 2D curve-following field: draw, solve, then drag a control point as one undo step',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await editor.open();
    await editor.generators.choose('generator', 'curve');
    await page.keyboard.press('c');
    const points: [number, number][] = [[-2.5, -1], [-1, 1], [1, -1], [2.5, 1]];
    for (const [x, y] of points) await editor.clickWorld(x, y);
    await page.keyboard.press('Enter');
    await editor.waitReady();
    // the default sampling: 0.8 sigma apart along the curve, no gap warning
    const element = (await editor.scene()).elements[0] as { sampling?: { spacing?: number } };
    expect(element.sampling).toEqual({ spacing: 0.4 });
    await expect(editor.generators.root.locator('.generator-gap-warning')).toBeEmpty();
    const solve = (await editor.lastSolve())!;
    expect(solve.report.particles).toBeGreaterThan(20);
    await expectDrawn(editor);
    await page.screenshot({ path: outputPath('screenshots', 'curve-2d.png') });

    const undoBefore = await page.evaluate(() => window.__jetfield!.undoCount);
    await editor.tool('Select');
    await editor.dragWorld([-1, 1], [-1, 1.6]);
    await editor.waitReady();
    const moved = (await editor.scene()).elements[0] as { controlPoints: number[][] };
    expect(Math.abs(moved.controlPoints[1][1] - 1.6)).toBeLessThan(0.03);
    expect(await page.evaluate(() => window.__jetfield!.undoCount)).toBe(undoBefore + 1);
    await page.keyboard.press('Control+z');
    const back = (await editor.scene()).elements[0] as { controlPoints: number[][] };
    expect(Math.abs(back.controlPoints[1][1] - 1)).toBeLessThan(0.03);
  },
);

test('select, box select, drag, delete, duplicate, undo and redo', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(-1, 0);
  await editor.clickWorld(1, 0);
  await expect.poll(async () => (await editor.scene()).particles.length).toBe(2);

  await page.keyboard.press('v');
  await editor.dragWorld([-2, -1], [2, 1]); // a box around both
  await expect
    .poll(() => page.evaluate(() => window.__jetfield!.selection.particles.length))
    .toBe(2);
  await page.keyboard.press('Control+d');
  await expect.poll(async () => (await editor.scene()).particles.length).toBe(4);
  await page.keyboard.press('Delete');
  await expect.poll(async () => (await editor.scene()).particles.length).toBe(2);
  await page.keyboard.press('Control+z');
  await expect.poll(async () => (await editor.scene()).particles.length).toBe(4);
  await page.keyboard.press('Control+Shift+z');
  await expect.poll(async () => (await editor.scene()).particles.length).toBe(2);

  // a drag is one undo step
  await editor.clickWorld(-2.5, 1.8); // empty: clears the selection
  const undoBefore = await page.evaluate(() => window.__jetfield!.undoCount);
  await editor.dragWorld([-1, 0], [-1.5, 1]);
  await editor.waitReady();
  const p = (await editor.scene()).particles[0].position;
  expect(Math.abs(p[0] + 1.5)).toBeLessThan(0.03);
  expect(Math.abs(p[1] - 1)).toBeLessThan(0.03);
  expect(await page.evaluate(() => window.__jetfield!.undoCount)).toBe(undoBefore + 1);
  await page.keyboard.press('Control+z');
  await expect.poll(async () => (await editor.scene()).particles[0].position[0]).toBeCloseTo(-1, 1);

  // shift-click adds to the selection; the help overlay lists the shortcuts
  await editor.clickWorld(-1, 0);
  await page.keyboard.down('Shift');
  await editor.clickWorld(1, 0);
  await page.keyboard.up('Shift');
  await expect
    .poll(() => page.evaluate(() => window.__jetfield!.selection.particles.length))
    .toBe(2);
  await page.keyboard.press('?');
  await expect(page.getByRole('dialog', { name: 'Keyboard shortcuts' })).toContainText(
    'Ctrl+Shift+Z',
  );
  await page.keyboard.press('Escape');
  await expect(page.getByRole('dialog', { name: 'Keyboard shortcuts' })).toBeHidden();
});

test(
  'a = 0 shows divergence in the readout, a = 1 brings it back to ~0; ' +
    'the inspector edits a particle',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await editor.open();
    await editor.clickWorld(-0.5, 0.3);
    await editor.clickWorld(0.8, -0.4);
    await editor.waitReady();
    expect(await editor.maxDivergence()).toBeLessThan(1e-6);

    await editor.scenePanel.setNumber('kernel a', 0);
    await expect.poll(async () => (await editor.scene()).kernel.a).toBe(0);
    await editor.waitReady();
    expect(await editor.maxDivergence()).toBeGreaterThan(1e-3);
    await expect(editor.report).toContainText('max |div u|');

    await editor.scenePanel.setNumber('kernel a', 1);
    await editor.waitReady();
    expect(await editor.maxDivergence()).toBeLessThan(1e-6);

    // inspector: make the selected particle a constrained 1-jet with a spin
    await editor.inspector.setNumber('sigma', 0.8);
    await expect.poll(async () => (await editor.scene()).particles[1].sigma).toBe(0.8);
    await editor.inspector.choose('order', '1-jet');
    await editor.inspector.choose('mode', 'constrained (targets)');
    await editor.inspector.setNumber('spin rate', 2);
    await editor.waitReady();
    const p = (await editor.scene()).particles[1];
    expect(p.targetGradient!.flat().map((x) => x + 0)).toEqual([0, -1, 1, 0]);
    const solve = (await editor.lastSolve())!;
    expect(solve.report.constrained).toBe(1);
    expect(solve.report.residual as number).toBeLessThan(1e-6);
    await page.screenshot({ path: outputPath('screenshots', 'inspector.png') });

    // the raw matrix: its trace is removed, and the panel says so
    await editor.inspector.root.getByRole('button', { name: 'Raw matrix (experts)' }).click();
    await editor.inspector.setNumber('G00 dux/dx', 1);
    await expect(editor.inspector.root.locator('.trace-note')).toContainText('trace 1 removed');
    const g = (await editor.scene()).particles[1].targetGradient!;
    expect(g[0][0] + g[1][1]).toBeCloseTo(0, 12);
    expect(g[0][0]).toBeCloseTo(0.5, 12);
  },
);

test(
  '2D: the wheel zooms, and clicks still land on the world point under the pointer',
  async ({ page }) => {
    const editor = new EditorPage(page);
    await editor.open();
    const [x0] = await editor.client(1, 0);
    const [cx, cy] = await editor.client(0, 0);
    await page.mouse.move(cx, cy);
    await page.mouse.wheel(0, -400);
    await expect
      .poll(async () => (await editor.client(1, 0))[0] - cx)
      .toBeGreaterThan(1.2 * (x0 - cx));
    await editor.clickWorld(0.4, 0.3);
    await editor.waitReady();
    const [px, py] = (await editor.scene()).particles[0].position;
    expect(Math.abs(px - 0.4)).toBeLessThan(0.01);
    expect(Math.abs(py - 0.3)).toBeLessThan(0.01);
  },
);

test('the scene survives a reload (autosave)', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(0.5, 0.5);
  await editor.waitReady();
  // the debounced save has written the scene (before, not by, the save on leaving the page)
  const saved = () =>
    page.evaluate(
      () => localStorage.getItem('jetfield.scene') === JSON.stringify(window.__jetfield!.scene),
    );
  await expect.poll(saved).toBe(true);
  await page.reload();
  await page.waitForFunction(() => window.__jetfield !== undefined);
  await expect.poll(async () => (await editor.scene()).particles.length).toBe(1);
  await editor.waitReady();
});

test(
  '3D: click on the drawing plane adds a particle; the move gizmo drags it as one undo step',
  async ({ page }) => {
    // every glyph's shader compiles and draws (three.js reports GLSL errors on the console)
    const problems: string[] = [];
    page.on('console', (m) => {
      if (m.type() === 'error' || /THREE\.|shader|GL_INVALID/i.test(m.text())) {
        if (!/GPU stall due to ReadPixels/.test(m.text())) problems.push(m.text());
      }
    });
    page.on('pageerror', (e) => problems.push(String(e)));
    const editor = new EditorPage(page);
    await editor.open();
    await editor.newScene(3);
    await editor.clickWorld(0.5, 0.5, 0);
    await editor.waitReady();
    const [p] = (await editor.scene()).particles;
    expect(p.position).toHaveLength(3);
    expect(Math.abs(p.position[0] - 0.5)).toBeLessThan(0.03);
    expect(Math.abs(p.position[1] - 0.5)).toBeLessThan(0.03);
    expect(p.position[2]).toBe(0);

    await page.keyboard.press('v');
    await editor.clickWorld(0.5, 0.5, 0);
    await expect
      .poll(() => page.evaluate(() => window.__jetfield!.selection.particles.length))
      .toBe(1);
    const undoBefore = await page.evaluate(() => window.__jetfield!.undoCount);
    // the gizmo's centre handle moves the particle in the view plane
    const [cx, cy] = await editor.hoverGizmo(0.5, 0.5, 0);
    const viewport = page.getByTestId('viewport');
    await expect(viewport).toHaveAttribute('data-gizmo', 'shown');
    const drawCalls = async () => Number(await viewport.getAttribute('data-draw-calls'));
    const shownCalls = await drawCalls();
    await page.mouse.down();
    await page.mouse.move(cx + 60, cy - 30, { steps: 6 });
    // hidden while it drags: its handles and helper lines were 19 draw calls a frame, each a
    // fixed cost on SwiftShader
    await expect(viewport).toHaveAttribute('data-gizmo', 'hidden while dragging');
    await expect.poll(drawCalls).toBeLessThanOrEqual(shownCalls - 10);
    const draggingCalls = await drawCalls();
    await page.mouse.up();
    await expect(viewport).toHaveAttribute('data-gizmo', 'shown');
    await editor.waitReady();
    await expect.poll(drawCalls).toBeGreaterThanOrEqual(draggingCalls + 10);
    const moved = (await editor.scene()).particles[0].position;
    expect(moved[0]).toBeGreaterThan(0.6);
    expect(await page.evaluate(() => window.__jetfield!.undoCount)).toBe(undoBefore + 1);
    await page.screenshot({ path: outputPath('screenshots', 'gizmo-3d.png') });
    await page.keyboard.press('Control+z');
    await expect
      .poll(async () => (await editor.scene()).particles[0].position[0])
      .toBeCloseTo(p.position[0], 6);
    expect(problems).toEqual([]);
  },
);

test(
  '3D: deleting the particle while its gizmo drags ends the drag, ' +
    'and the gizmo of the next particle drags',
  async ({ page }) => {
    const errors: string[] = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    const editor = new EditorPage(page);
    await editor.open();
    await editor.newScene(3);
    await editor.clickWorld(0.5, 0.5, 0);
    await editor.waitReady();
    await editor.clickWorld(-0.8, -0.6, 0);
    await editor.waitReady();
    expect((await editor.scene()).particles).toHaveLength(2);
    const viewport = page.getByTestId('viewport');
    await page.keyboard.press('v');
    await editor.clickWorld(0.5, 0.5, 0);
    await expect(viewport).toHaveAttribute('data-gizmo', 'shown');
    const [cx, cy] = await editor.hoverGizmo(0.5, 0.5, 0);
    await page.mouse.down();
    await page.mouse.move(cx + 30, cy - 20, { steps: 4 });
    await expect(viewport).toHaveAttribute('data-gizmo', 'hidden while dragging');
    await page.keyboard.press('Delete');
    await page.mouse.up();
    await expect.poll(async () => (await editor.scene()).particles.length).toBe(1);
    await expect(viewport).toHaveAttribute('data-gizmo', 'none');
    await editor.waitReady();
    // the other particle's gizmo: shown, and it drags (a stuck drag would refuse this)
    const [other] = (await editor.scene()).particles;
    await editor.clickWorld(other.position[0], other.position[1], 0);
    await expect(viewport).toHaveAttribute('data-gizmo', 'shown');
    const [ox, oy] = await editor.hoverGizmo(other.position[0], other.position[1], 0);
    await page.mouse.down();
    await page.mouse.move(ox + 50, oy - 20, { steps: 5 });
    await expect(viewport).toHaveAttribute('data-gizmo', 'hidden while dragging');
    await page.mouse.up();
    await expect(viewport).toHaveAttribute('data-gizmo', 'shown');
    await editor.waitReady();
    expect((await editor.scene()).particles[0].position[0]).toBeGreaterThan(
      other.position[0] + 0.1,
    );
    expect(errors).toEqual([]);
  },
);
