/**
 * The 3D camera (#20): a left-drag orbits with any tool, the Add tool included (a click without
 * drag places a particle); the camera frames the whole box on New 3D; an orbited camera comes
 * back after a reload.
 */
import { expect, test } from '@playwright/test';
import { EditorPage } from './pages/editorPage';

/** Client points of the 8 corners of the box [-3, 3]^3 (the default 3D scene). */
async function corners(editor: EditorPage): Promise<[number, number][]> {
  const out: [number, number][] = [];
  for (let k = 0; k < 8; k++) {
    const c = [0, 1, 2].map((i) => ((k >> i) & 1 ? 3 : -3));
    out.push(await editor.client(c[0], c[1], c[2]));
  }
  return out;
}

async function expectBoxInView(editor: EditorPage): Promise<void> {
  const rect = (await editor.canvas.boundingBox())!;
  for (const [x, y] of await corners(editor)) {
    expect(x).toBeGreaterThanOrEqual(rect.x);
    expect(x).toBeLessThanOrEqual(rect.x + rect.width);
    expect(y).toBeGreaterThanOrEqual(rect.y);
    expect(y).toBeLessThanOrEqual(rect.y + rect.height);
  }
}

test('3D: Add orbits on drag, places on click; the camera frames the box, is kept', async ({
  page,
}) => {
  test.setTimeout(90_000);
  const editor = new EditorPage(page);
  await editor.open();
  await editor.newScene(3);
  await expectBoxInView(editor);
  const framed = await editor.client(3, 3, 3);
  await expect(
    page.getByRole('toolbar', { name: 'tools' }).getByRole('button', { name: 'Add', exact: true }),
  ).toHaveAttribute('aria-pressed', 'true');

  // a drag from empty space orbits: the box turns, nothing is placed
  const rect = (await editor.canvas.boundingBox())!;
  const start = [rect.x + rect.width * 0.15, rect.y + rect.height * 0.85];
  await page.mouse.move(start[0], start[1]);
  await page.mouse.down();
  await page.mouse.move(start[0] + 160, start[1] - 40, { steps: 10 });
  await page.mouse.up();
  const orbited = await editor.client(3, 3, 3);
  expect(Math.hypot(orbited[0] - framed[0], orbited[1] - framed[1])).toBeGreaterThan(20);
  expect((await editor.scene()).particles).toHaveLength(0);

  // a click without drag places a particle on the drawing plane
  await editor.clickWorld(1, 1, 0);
  await expect(editor.viewport).toHaveAttribute('data-particle-count', '1');
  const placed = (await editor.scene()).particles[0].position;
  expect(placed[0]).toBeCloseTo(1, 1);
  expect(placed[1]).toBeCloseTo(1, 1);
  expect(placed[2]).toBe(0);

  // a reload keeps the orbited camera
  await page.reload();
  await expect(editor.viewport).toHaveAttribute('data-particle-count', '1');
  await expect(editor.viewport).toHaveAttribute('data-dim', '3');
  await expect
    .poll(async () => {
      const [x, y] = await editor.client(3, 3, 3);
      return Math.hypot(x - orbited[0], y - orbited[1]);
    })
    .toBeLessThan(1);

  // New 3D frames the box again
  await editor.newScene(3);
  await expect
    .poll(async () => {
      const [x, y] = await editor.client(3, 3, 3);
      return Math.hypot(x - framed[0], y - framed[1]);
    })
    .toBeLessThan(1);
  await expectBoxInView(editor);
});

test('a particle dragged past the box stops at its face, and the status says so', async ({
  page,
}) => {
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(2, 0);
  await expect(editor.viewport).toHaveAttribute('data-particle-count', '1');
  await editor.tool('Select');
  // every text the status line shows (the hint is superseded by the next solve's line)
  await page.evaluate(() => {
    const seen: string[] = [];
    (window as unknown as { statusSeen: string[] }).statusSeen = seen;
    const status = document.getElementById('status')!;
    // each record's own text: the line may change again before the observer runs
    new MutationObserver((records) => {
      for (const r of records) {
        for (const node of r.addedNodes) seen.push(node.textContent ?? '');
        if (r.oldValue !== null) seen.push(r.oldValue);
      }
    }).observe(status, {
      childList: true,
      characterData: true,
      characterDataOldValue: true,
      subtree: true,
    });
  });
  // the box is x -3..3: a drag to x 3.5 (still on the canvas) ends on the face
  await editor.dragWorld([2, 0], [3.5, 0.5]);
  await expect.poll(async () => (await editor.scene()).particles[0].position[0]).toBe(3);
  expect((await editor.scene()).particles[0].position[1]).toBeCloseTo(0.5, 1);
  const told = () =>
    page.evaluate(() =>
      (window as unknown as { statusSeen: string[] }).statusSeen.some((t) =>
        t.includes('Kept inside the box'),
      ),
    );
  await expect.poll(told).toBe(true);
});
