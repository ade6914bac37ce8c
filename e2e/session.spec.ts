import { expect, type Page, test } from '@playwright/test';
import { EditorPage } from './pages/editorPage';

test(
  'quick edits (six clicks adding particles) end with the lines of the last revision only',
  async ({ page, request }) => {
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
      return {
        revision: hook.revision,
        shown: hook.shownRevision,
        done: hook.lastDone,
        lines: hook.lastResult!.lines,
      };
    });
    expect(state.revision).toBe(before + targets.length);
    expect(state.shown).toBe(state.revision);
    expect(state.done!.revision).toBe(state.revision);
    // Whether older revisions were dropped or finished first depends on how fast each is traced;
    // dropping itself is tested against the server in test_api_session.py.
    expect(state.done!.dropped).toBeLessThan(targets.length);

    // the lines drawn are the final scene's: the REST answer for that scene on the field the
    // session's full pass follows (the B-spline grid sample), to float32
    const rest = await (
      await request.post('/api/streamlines', {
        data: { scene, maxLines: 200, seed: 0, field: 'grid' },
      })
    ).json();
    expect(state.lines.length).toBe(rest.lines.length);
    expect(await editor.probe('lineCount')).toBe(rest.lines.length);
    state.lines.forEach((line, j) => {
      expect(line.points.length).toBe(rest.lines[j].points.length);
      const [x0, y0] = line.points[0];
      expect(Math.abs(x0 - rest.lines[j].points[0][0])).toBeLessThan(1e-5);
      expect(Math.abs(y0 - rest.lines[j].points[0][1])).toBeLessThan(1e-5);
    });

    // Nothing stale redraws the view afterwards. Every redraw of the lines from now on is recorded
    // with the revision it shows; one more click is the later event: the socket delivers in order,
    // so whatever the server sent before its answer to that click has arrived by then, and the
    // first redraw recorded must be that answer's (the lines above stayed until it).
    await editor.viewport.evaluate((el) => {
      const redraws: number[] = [];
      (window as unknown as { __redraws: number[] }).__redraws = redraws;
      const record = () => redraws.push(window.__jetfield!.shownRevision);
      new MutationObserver((records) => records.forEach(record)).observe(el, {
        attributes: true,
        attributeFilter: ['data-line-count'],
      });
    });
    await editor.clickWorld(-0.5, -1.5);
    await page.waitForFunction(
      (revision) => window.__jetfield!.lastDone?.revision === revision,
      state.revision + 1,
    );
    const redraws = await page.evaluate(
      () => (window as unknown as { __redraws: number[] }).__redraws,
    );
    expect(redraws.length).toBeGreaterThan(0);
    expect(redraws[0]).toBe(state.revision + 1);
  },
);

test('the coarse pass is drawn before the full set', async ({ page }) => {
  const editor = new EditorPage(page);
  await editor.open();
  await page.evaluate(() => {
    const seen: string[] = [];
    (window as unknown as { __statuses: string[] }).__statuses = seen;
    new MutationObserver(() =>
      seen.push(document.getElementById('status')!.textContent ?? ''),
    ).observe(document.getElementById('status')!, {
      childList: true,
      characterData: true,
      subtree: true,
    });
  });
  await editor.clickWorld(-1, 0.5);
  await editor.waitReady();
  const statuses = await page.evaluate(
    () => (window as unknown as { __statuses: string[] }).__statuses,
  );
  const preview = statuses.findIndex((s) => /preview lines so far/.test(s));
  const final = statuses.findIndex((s) => /^\d+ streamlines/.test(s));
  expect(preview).toBeGreaterThanOrEqual(0);
  expect(final).toBeGreaterThan(preview);
});

/** What went over the live session's socket: scene messages sent, and each answer's kind. */
interface SessionTraffic {
  sent: Array<{ revision: number; interactive?: boolean }>;
  received: Array<{
    revision: number | null;
    kind: 'solve' | 'done' | 'error' | 'coarse' | 'full';
  }>;
}

/** Record the page's session traffic from now on (binary batch: pass at byte 7, revision at 8). */
function recordSession(page: Page): SessionTraffic {
  const traffic: SessionTraffic = { sent: [], received: [] };
  page.on('websocket', (socket) => {
    if (!socket.url().endsWith('/api/session')) return;
    socket.on('framesent', ({ payload }) => traffic.sent.push(JSON.parse(String(payload))));
    socket.on('framereceived', ({ payload }) => {
      if (typeof payload === 'string') {
        const { revision, type } = JSON.parse(payload);
        traffic.received.push({ revision, kind: type });
      } else {
        traffic.received.push({
          revision: payload.readUInt32LE(8),
          kind: payload[7] === 0 ? 'coarse' : 'full',
        });
      }
    });
  });
  return traffic;
}

test(
  'a drag step is interactive: a pointer held still gets the full set after the hold, ' +
    'the release makes a new revision that finishes',
  async ({ page }) => {
    const editor = new EditorPage(page);
    const traffic = recordSession(page);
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
      return hook.lastDone?.revision === hook.revision
        ? { ...hook.lastDone, shown: hook.shownRevision, revision: hook.revision }
        : null;
    });
    const step = (await held.jsonValue())!;
    expect(step.shown).toBe(step.revision);
    expect(step.lines).toBeGreaterThan(0);
    // the step went out as interactive, so the server held its full pass back for a next step
    // (app/session/connection.py; test_api_session.py times the 0.1 s hold on the server's clock):
    // its coarse pass came first, then, no step following, the full set and its done
    const answers = () =>
      traffic.received.filter((m) => m.revision === step.revision).map((m) => m.kind);
    // the page may read the done before Playwright reports its frame
    await expect.poll(() => answers().at(-1)).toBe('done');
    expect(traffic.sent.find((m) => m.revision === step.revision)?.interactive).toBe(true);
    const kinds = answers();
    expect(kinds.slice(0, 2)).toEqual(['solve', 'coarse']);
    expect(kinds.length).toBeGreaterThan(3);
    expect(kinds.slice(2, -1).every((kind) => kind === 'full')).toBe(true);
    await page.mouse.up();
    await editor.waitReady();
    const release = await page.evaluate(() => ({
      done: window.__jetfield!.lastDone!,
      revision: window.__jetfield!.revision,
    }));
    expect(release.revision).toBe(step.revision + 1);
    expect(release.done.revision).toBe(release.revision);
    // the release is an ordinary revision
    expect(traffic.sent.find((m) => m.revision === release.revision)?.interactive).toBeUndefined();
  },
);
