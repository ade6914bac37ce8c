import { expect, test } from '@playwright/test';
import { EditorPage } from './pages/editorPage';

test('quick edits (six clicks adding particles) end with the lines of the last revision only', async ({ page, request }) => {
  const editor = new EditorPage(page);
  await editor.open();
  const targets: Array<[number, number]> = [
    [-2, -1],
    [-1, 1],
    [0.5, -0.5],
    [1.5, 1],
    [2, -1.2],
    [0.8, 0.4],
  ];
  const before = await page.evaluate(() => window.__jetfield!.revision);
  for (const [x, y] of targets) await editor.clickWorld(x, y); // no waiting in between
  await editor.waitReady();

  const scene = await editor.scene();
  // every click of the add tool adds a particle; the last one is where the last click was
  expect(scene.particles).toHaveLength(targets.length);
  const [px, py] = scene.particles[targets.length - 1].position;
  expect(Math.abs(px - 0.8)).toBeLessThan(0.013);
  expect(Math.abs(py - 0.4)).toBeLessThan(0.013);

  const state = await page.evaluate(() => {
    const hook = window.__jetfield!;
    return { revision: hook.revision, shown: hook.shownRevision, done: hook.lastDone, lines: hook.lastResult!.lines };
  });
  expect(state.revision).toBe(before + targets.length);
  expect(state.shown).toBe(state.revision);
  expect(state.done!.revision).toBe(state.revision);
  // Whether older revisions were dropped or finished first depends on timing (a revision takes
  // tens of ms now); dropping itself is tested against the server in test_api_session.py.
  expect(state.done!.dropped).toBeLessThan(targets.length);

  // the lines drawn are the final scene's: the REST answer for that scene on the field the
  // session's full pass follows (the B-spline grid sample), to float32
  const rest = await (
    await request.post('/api/streamlines', { data: { scene, maxLines: 200, seed: 0, field: 'grid' } })
  ).json();
  expect(state.lines.length).toBe(rest.lines.length);
  expect(await editor.probe('lineCount')).toBe(rest.lines.length);
  state.lines.forEach((line, j) => {
    expect(line.points.length).toBe(rest.lines[j].points.length);
    const [x0, y0] = line.points[0];
    expect(Math.abs(x0 - rest.lines[j].points[0][0])).toBeLessThan(1e-5);
    expect(Math.abs(y0 - rest.lines[j].points[0][1])).toBeLessThan(1e-5);
  });

  // nothing stale redraws the view afterwards
  await page.waitForTimeout(300);
  expect(await page.evaluate(() => window.__jetfield!.shownRevision)).toBe(state.revision);
  expect(await editor.probe('lineCount')).toBe(rest.lines.length);
});

test('the coarse pass is drawn before the full set', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  await page.evaluate(() => {
    const seen: string[] = [];
    (window as unknown as { __statuses: string[] }).__statuses = seen;
    new MutationObserver(() => seen.push(document.getElementById('status')!.textContent ?? '')).observe(
      document.getElementById('status')!,
      { childList: true, characterData: true, subtree: true },
    );
  });
  await editor.clickWorld(-1, 0.5);
  await editor.waitReady();
  const statuses = await page.evaluate(() => (window as unknown as { __statuses: string[] }).__statuses);
  const preview = statuses.findIndex((s) => /preview lines so far/.test(s));
  const final = statuses.findIndex((s) => /^\d+ streamlines/.test(s));
  expect(preview).toBeGreaterThanOrEqual(0);
  expect(final).toBeGreaterThan(preview);
});

test('a drag step is interactive: a pointer held still gets the full set after the hold, the release makes a new revision that finishes', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  await editor.clickWorld(-1, 0);
  await editor.waitReady();
  await page.keyboard.press('v');
  const [x0, y0] = await editor.client(-1, 0);
  const [x1, y1] = await editor.client(0, 0.5);
  await page.mouse.move(x0, y0);
  await page.mouse.down();
  await page.mouse.move(x1, y1, { steps: 6 });
  // held still: the last step's revision finishes while the button is down
  const held = await page.waitForFunction(() => {
    const hook = window.__jetfield!;
    return hook.lastDone?.revision === hook.revision ? { ...hook.lastDone, shown: hook.shownRevision, revision: hook.revision } : null;
  });
  const step = (await held.jsonValue())!;
  expect(step.shown).toBe(step.revision);
  expect(step.lines).toBeGreaterThan(0);
  // the server held its full pass back for a next step first (app/session/connection.py, 0.1 s)
  expect(step.elapsedMs).toBeGreaterThanOrEqual(100);
  await page.mouse.up();
  await editor.waitReady();
  const release = await page.evaluate(() => ({ done: window.__jetfield!.lastDone!, revision: window.__jetfield!.revision }));
  expect(release.revision).toBe(step.revision + 1);
  expect(release.done.revision).toBe(release.revision);
});
