import { expect, test } from '@playwright/test';
import { outputPath } from './outputDir';
import { EditorPage } from './pages/editorPage';

/** The Motion panel's state (published on its root as data-*). */
const motion = async (editor: EditorPage) =>
  editor.page.getByTestId('motion-panel').evaluate((el) => ({ ...(el as HTMLElement).dataset }));

test('dynamics: run, play, pause, step, reset, the energy; keyframes added, scrubbed', async ({
  page,
}) => {
  // a loaded machine draws few frames a second with SwiftShader
  test.setTimeout(120_000);
  const editor = new EditorPage(page);
  await editor.open();
  // two default particles (momentum +x), close enough to push each other
  await editor.clickWorld(-1, 0);
  await editor.waitReady(30_000);
  await editor.clickWorld(-0.4, 0.3);
  await editor.waitReady(30_000);
  const panel = page.getByTestId('motion-panel');
  await expect(panel).toHaveAttribute('data-source', 'none');

  // long enough (at the same step) that a loaded machine sees it playing before it ends
  await page.getByTestId('motion-duration').fill('4');
  await page.getByTestId('motion-steps').fill('160');
  await page.getByTestId('motion-run').click();
  await expect(panel).toHaveAttribute('data-source', 'run', { timeout: 60_000 });
  await expect(panel).toHaveAttribute('data-frames', '161');
  await expect(panel).toHaveAttribute('data-frame', '0');
  const energy0 = Number((await motion(editor)).energy);
  expect(energy0).toBeGreaterThan(0);
  await expect(page.getByTestId('motion-readout')).toContainText('energy');

  await page.getByTestId('motion-step').click();
  await expect(panel).toHaveAttribute('data-frame', '1');
  // the energy is conserved by the run (RK4 at a small step)
  expect(Math.abs(Number((await motion(editor)).energy) / energy0 - 1)).toBeLessThan(1e-4);

  await page.getByTestId('motion-play').click();
  await expect(panel).toHaveAttribute('data-playing', 'true');
  await expect.poll(async () => Number((await motion(editor)).frame), { timeout: 20_000 })
    .toBeGreaterThan(3);  // prettier-ignore
  await page.getByTestId('motion-pause').click();
  await expect(panel).toHaveAttribute('data-playing', 'false');
  const paused = (await motion(editor)).frame;
  await editor.animationFrames(20);
  expect((await motion(editor)).frame).toBe(paused);
  await page.screenshot({ path: outputPath('screenshots', 'dynamics-2d.png') });

  await page.getByTestId('motion-reset').click();
  await expect(panel).toHaveAttribute('data-frame', '0');
  expect(Number((await motion(editor)).energy)).toBe(energy0);

  // the frame slider seeks
  await page.getByTestId('motion-frame').fill('20');
  await expect(panel).toHaveAttribute('data-frame', '20');

  // keys: the designed state at t = 0, the run's frame 20 at t = 1
  await page.getByTestId('motion-reset').click();
  await page.getByTestId('key-time').fill('0');
  await page.getByTestId('key-add').click();
  await expect(panel).toHaveAttribute('data-keys', '1');
  await page.getByTestId('motion-frame').fill('20');
  await page.getByTestId('key-time').fill('1');
  await page.getByTestId('key-add').click();
  await expect(panel).toHaveAttribute('data-keys', '2');
  const timeline = (await editor.scene()).timeline!;
  expect(timeline.keys.map((k) => k.time)).toEqual([0, 1]);
  expect(timeline.keys[0].particles).toHaveLength(2);

  await page.getByTestId('key-play').click();
  await expect(panel).toHaveAttribute('data-source', 'timeline');
  await page.getByTestId('motion-pause').click();
  await page.getByTestId('motion-frame').fill('0.5');
  await expect.poll(async () => Number((await motion(editor)).time)).toBeCloseTo(0.5, 6);
  await page.getByTestId('key-item').filter({ hasText: 't = 1' }).getByRole('button').first()
    .click();  // prettier-ignore
  await expect.poll(async () => Number((await motion(editor)).time)).toBe(1);

  // loop: playing past the last key starts again at the first
  await page.getByTestId('key-loop').check();
  await expect.poll(async () => (await editor.scene()).timeline?.loop).toBe(true);
  await page.getByTestId('motion-play').click();
  await expect(panel).toHaveAttribute('data-playing', 'true');
  await expect.poll(async () => Number((await motion(editor)).time), { timeout: 20_000 })
    .toBeLessThan(0.9);  // prettier-ignore
  await page.getByTestId('motion-pause').click();

  // the keys undo with the scene
  await page.keyboard.press('Control+z');
  await expect(panel).toHaveAttribute('data-keys', '2');
  await expect.poll(async () => (await editor.scene()).timeline?.loop).toBe(false);

  // the brush: a stroke drives a particle; it becomes keys (its momentum blended with b)
  await page.getByTestId('brush-blend').fill('1');
  await page.getByTestId('brush-arm').click();
  await expect(editor.viewport).toHaveAttribute('data-brush', 'armed');
  const particlesBefore = (await editor.scene()).particles.length;
  const [x0, y0] = await editor.client(-2, -1);
  const [x1, y1] = await editor.client(2, 1);
  await page.mouse.move(x0, y0);
  await page.mouse.down();
  // each move is its own event, so the stroke has a duration (its velocity is distance / time)
  for (let k = 1; k <= 12; k++)
    await page.mouse.move(x0 + ((x1 - x0) * k) / 12, y0 + ((y1 - y0) * k) / 12);
  // while the stroke is held, the deformed grid is shown and the field carries its vertices
  await expect(page.getByTestId('motion-grid')).toBeChecked();
  await expect(editor.viewport).toHaveAttribute('data-flow-grid', 'shown');
  await expect.poll(async () => Number(await editor.viewport.getAttribute('data-flow-grid-moved')))
    .toBeGreaterThan(1e-3);  // prettier-ignore
  await page.screenshot({ path: outputPath('screenshots', 'brush-grid-2d.png') });
  await page.mouse.up();
  await expect(editor.viewport).not.toHaveAttribute('data-brush', 'armed');
  await expect(panel).toHaveAttribute('data-source', 'timeline');
  const brushed = (await editor.scene()).timeline!;
  expect(brushed.keys.length).toBeGreaterThanOrEqual(2);
  const ids = brushed.keys[0].particles.map((p) => p.id);
  expect(ids).toContain('brush');
  const first = brushed.keys[0].particles.find((p) => p.id === 'brush')!;
  const last = brushed.keys[brushed.keys.length - 1].particles.find((p) => p.id === 'brush')!;
  expect(last.position[0] - first.position[0]).toBeGreaterThan(3);
  expect(first.momentum[0]).toBeGreaterThan(0);
  // the drag added no particle to the design (the tools did not see it)
  expect((await editor.scene()).particles).toHaveLength(particlesBefore);
  await page.getByTestId('motion-grid').uncheck();
  await expect(editor.viewport).toHaveAttribute('data-flow-grid', 'hidden');
});

test('brush: a 1-jet spin template and a scatter of particles become keys with mu', async ({
  page,
}) => {
  test.setTimeout(120_000);
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(0, 1.5);
  await editor.waitReady(30_000);
  const panel = page.getByTestId('motion-panel');
  await page.getByTestId('brush-blend').fill('0.5');
  await page.getByTestId('brush-sigma').fill('0.5');
  await expect(page.getByTestId('brush-template')).toBeDisabled();
  await page.getByTestId('brush-particle').selectOption('1-jet');
  await page.getByTestId('brush-template').selectOption('spin-ccw');
  await page.getByTestId('brush-strength').fill('2');
  await page.getByTestId('brush-scatter').fill('4');
  await page.getByTestId('brush-radius').fill('0.6');
  await page.getByTestId('brush-seed').fill('3');
  await page.getByTestId('brush-arm').click();
  const [x0, y0] = await editor.client(-2, -0.5);
  const [x1, y1] = await editor.client(2, -0.5);
  await page.mouse.move(x0, y0);
  await page.mouse.down();
  for (let k = 1; k <= 12; k++)
    await page.mouse.move(x0 + ((x1 - x0) * k) / 12, y0 + ((y1 - y0) * k) / 12);
  // while the stroke is held, the brushed particle and its scatter are shown
  await expect(panel).toHaveAttribute('data-stroke-particles', '5');
  await page.screenshot({ path: outputPath('screenshots', 'brush-scatter-2d.png') });
  await page.mouse.up();
  await expect(panel).toHaveAttribute('data-source', 'timeline');
  await expect(panel).not.toHaveAttribute('data-stroke-particles', /.*/);

  const keys = (await editor.scene()).timeline!.keys;
  expect(keys.length).toBeGreaterThanOrEqual(2);
  const scattered = ['scatter0', 'scatter1', 'scatter2', 'scatter3'];
  for (const key of keys) {
    const ids = key.particles.map((p) => p.id);
    expect(ids).toEqual(expect.arrayContaining(['brush', ...scattered]));
    const brush = key.particles.find((p) => p.id === 'brush')!;
    // a counter-clockwise spin: mu's antisymmetric part turns the fluid CCW (conventions.md)
    expect(brush.mu![1][0] - brush.mu![0][1]).toBeGreaterThan(0);
    expect(brush.mu![0][0] + brush.mu![1][1]).toBeCloseTo(0, 9);
  }
  const [first, last] = [keys[0], keys[keys.length - 1]];
  const start = first.particles.find((p) => p.id === 'brush')!.position;
  for (const id of scattered) {
    const [a, b] = [first, last].map((k) => k.particles.find((p) => p.id === id)!);
    expect(Math.hypot(a.position[0] - start[0], a.position[1] - start[1])).toBeLessThanOrEqual(0.6);
    expect(a.mu).toBeUndefined();
    // they moved and their momenta changed with the dynamics
    expect(b.position).not.toEqual(a.position);
    expect(b.momentum).not.toEqual(a.momentum);
  }
});
