#!/usr/bin/env node
/**
 * Frame times of the editor while a particle is dragged with live streamlines (issue 5: 60 fps
 * while dragging), against an idle baseline measured in the same run and the same page.
 *
 * Starts the server as the e2e config does (.venv/bin/python -m app, built frontend/dist), opens
 * the editor in Debian's Chromium (headless, no GPU: WebGL runs on SwiftShader, on the CPU),
 * loads a preset from examples/ through the autosave slot, waits for its streamlines, then:
 *
 * - idle: records requestAnimationFrame timestamps for --seconds with nothing happening;
 * - pan: the same while the right button pans the view (every frame redrawn, no new revision):
 *   what the renderer alone does in this page, the reference for the drags;
 * - drag: records them again while the mouse drags the preset's first particle along a circle
 *   (from the press: the pointer is moved onto the particle and its hover drawn before),
 *   once per interactive resolution (--resolutions, set through the scene panel's
 *   "interactive resolution" list; `full` is the feature off, the baseline of the ratio column),
 *   the pan and the drags repeated --repeat times interleaved so a load change hits all alike. The
 *   pointer moves are sent at 60 per second of wall time without waiting for the page (as a real
 *   mouse does: Chromium coalesces them per frame), every move a new revision of the scene; the
 *   editor sends the newest to the live session as soon as the one before has answered
 *   (api/session.ts), and draws the solves and streamline batches as they arrive;
 * - optionally the same drags with the arrows and tracers on (--overlays);
 * - --flow-view opens the editor with every drawing of the Flow view panel on (lines coloured by
 *   vorticity, the vorticity slice, dashes animated while idle, tracer trails, the 3D depth cue),
 *   through its stored settings (a build without the panel ignores them); the pages not being
 *   measured stop their animation meanwhile (an animating page beside the measured one would be
 *   counted); --flow-view-in B,C turns them on in those builds' pages only and every drawing off
 *   in the others (what the flow view costs: the same build on and off);
 * - with --compare DIR, all of it again for a second frontend build (DIR: a `vite build --outDir`
 *   folder) behind its own server (same backend) in a second page of the same browser, the two
 *   builds' pans and drags taking turns in every repeat, then a table of B / A per run: a frontend
 *   change measured against its baseline in one process, interleaved, where runs alternated by hand
 *   minutes apart met different phases of this VM's speed. --compare may be given again (builds C,
 *   D, ...; the same folder twice is fine, e.g. with --flow-view-in), each compared with A;
 * - --idle-after S: each page's idle row starts with a pointer move over the view (someone was
 *   there); a second idle row is recorded S seconds after that move, the page left alone
 *   meanwhile (the Flow view's dashes hold on a page left alone: what an unattended editor
 *   costs). The comparison tables give the Chromium CPU of the idle rows as a share of a core.
 *
 * Prints a markdown table: frame-time median / p95 / max, achieved fps (frames / elapsed), the
 * editor's own renders per second (frames whose picture changed), the drawing-buffer sizes seen,
 * revisions shown, long tasks (> 50 ms), with the machine, load average, Chromium version and
 * WebGL renderer; then the CPU each process used during each run (from /proc) and the machine's
 * busy, idle and stolen time (a VM's cores taken by the hypervisor: runs with more than 10 % of
 * a core stolen are flagged, they measured a slower machine). A preset without particles (the
 * 3D ones are generators only) gets one 0-jet at its bounds' centre to drag.
 *
 * --ceiling adds, last in every repeat, the same pointer drag over a page holding only a WebGL
 *   canvas in the editor's place, at the smallest buffer its drags drew at, cleared once per frame that
 *   follows a move: the frame rate this browser reaches on this machine with no scene, no script
 *   and no server work, the ceiling the editor's drags are measured against.
 *
 * --profile adds the top functions by self time during the first drag (Chrome DevTools CPU
 * profile of the page's main thread). --trace records a Chrome trace of each resolution's first
 * drag (renderer, GPU process, compositor) and prints the busiest events and threads: on
 * SwiftShader the renderer's main thread waits on the GPU process (WaitForGetOffset: the canvas
 * read back for software compositing), which scales with drawing-buffer pixels, while the
 * compositor's SoftwareRenderer::DoDrawQuad draws the page (an up-scaled canvas costs it more).
 * TRACE_OUT=prefix also writes each trace's raw events to prefix.1.json, prefix.2.json, ... (in
 * the order the traces end), for a look at single frames.
 *
 *   node bench/bench_drag.mjs [--preset vortex-pair-2d] [--seconds 4] [--port 8793] [--overlays] [--profile]
 *     [--resolutions full,auto] [--repeat 1] [--trace] [--compare BUILT_FRONTEND_DIR] [--ceiling]
 *     [--flow-view | --flow-view-in B,C] [--idle-after S]
 */
import { spawn, execSync } from 'node:child_process';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from '@playwright/test';
import { cpuByRole, cpuShares } from './cpu.mjs';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..');
/** --flow-view: the Flow view panel's settings (frontend/src/model/flowViewSettings.ts), all on. */
const FLOW_VIEW_ON = { coloring: 'vorticity', dashes: true, animate: true, slice: 'vorticity', trails: true, depthCue: true };
/** --flow-view-in: the pages of the other builds, every drawing of the panel off. */
const FLOW_VIEW_OFF = { coloring: 'speed', dashes: false, animate: false, slice: 'off', trails: false, depthCue: false };

function parseArgs(argv) {
  const args = { preset: 'vortex-pair-2d', seconds: 4, port: 8793, overlays: false, flowView: false, flowViewIn: null, profile: false, trace: false, resolutions: ['full', 'auto'], repeat: 1, compare: [], ceiling: false, idleAfter: null };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--overlays') args.overlays = true;
    else if (a === '--flow-view') args.flowView = true;
    else if (a === '--flow-view-in') args.flowViewIn = String(argv[++i]).split(',');
    else if (a === '--profile') args.profile = true;
    else if (a === '--trace') args.trace = true;
    else if (a === '--preset') args.preset = argv[++i];
    else if (a === '--seconds') args.seconds = Number(argv[++i]);
    else if (a === '--port') args.port = Number(argv[++i]);
    else if (a === '--resolutions') args.resolutions = String(argv[++i]).split(',');
    else if (a === '--repeat') args.repeat = Number(argv[++i]);
    else if (a === '--compare') args.compare.push(argv[++i]);
    else if (a === '--ceiling') args.ceiling = true;
    else if (a === '--idle-after') args.idleAfter = Number(argv[++i]);
    else if (a === '--help' || a === '-h') {
      console.log('usage: node bench/bench_drag.mjs [--preset NAME] [--seconds S] [--port P] [--overlays] [--flow-view] [--profile] [--resolutions full,auto,1/2,1/4] [--repeat N] [--trace] [--compare BUILT_FRONTEND_DIR]... [--ceiling] [--flow-view-in B,C] [--idle-after S]');
      process.exit(0);
    } else {
      console.error(`unknown argument ${JSON.stringify(a)} (see --help)`);
      process.exit(2);
    }
  }
  if (!(args.seconds > 0)) {
    console.error(`--seconds must be > 0, got ${args.seconds}`);
    process.exit(2);
  }
  const known = ['auto', 'full', '1/2', '1/4'];
  const unknown = args.resolutions.filter((r) => !known.includes(r));
  if (unknown.length || !args.resolutions.length) {
    console.error(`--resolutions takes a comma-separated list of ${known.join(', ')}; got ${JSON.stringify(unknown.join(','))}`);
    process.exit(2);
  }
  if (args.idleAfter !== null && !(args.idleAfter > args.seconds)) {
    console.error(`--idle-after must be a number of seconds above --seconds (${args.seconds}), got ${args.idleAfter}`);
    process.exit(2);
  }
  if (!Number.isInteger(args.repeat) || args.repeat < 1) {
    console.error(`--repeat must be an integer >= 1, got ${args.repeat}`);
    process.exit(2);
  }
  // the server resolves them from the repository root, not from here
  args.compare = args.compare.map((dir) => resolve(dir));
  for (const dir of args.compare) {
    if (!existsSync(join(dir, 'index.html'))) {
      console.error(`--compare takes a built frontend (a folder with index.html, e.g. from vite build --outDir DIR); ${JSON.stringify(dir)} has none`);
      process.exit(2);
    }
  }
  if (args.flowViewIn) {
    const labels = ['A', ...args.compare.map((_, i) => String.fromCharCode(66 + i))];
    const unknownBuilds = args.flowViewIn.filter((l) => !labels.includes(l));
    if (unknownBuilds.length || args.flowView) {
      console.error(`--flow-view-in takes builds of this run (${labels.join(', ')}), without --flow-view; got ${JSON.stringify(args.flowViewIn.join(','))}`);
      process.exit(2);
    }
  }
  if (!Number.isInteger(args.port) || args.port <= 0) {
    console.error(`--port must be a port number, got ${args.port}`);
    process.exit(2);
  }
  return args;
}

async function waitForHealth(url, server, timeoutMs = 60_000) {
  const start = Date.now();
  while (Date.now() - start < timeoutMs) {
    if (server.exitCode !== null) throw new Error(`the server exited with code ${server.exitCode}`);
    try {
      const res = await fetch(url);
      if (res.ok) return;
    } catch {
      // not up yet
    }
    await new Promise((r) => setTimeout(r, 250));
  }
  throw new Error(`the server did not answer ${url} within ${timeoutMs / 1000} s`);
}

/** Above this share of a core stolen by the hypervisor during a run, its row is flagged. */
const STEAL_WARNING = 0.1;

/** Editor renders per second of a recorded run. */
const rendersPerSecond = (r) => (1000 * r.renders) / (r.stamps[r.stamps.length - 1] - r.stamps[0]);

/**
 * Chromium's CPU time (GPU process, renderers, the rest) per editor render of a run, in ms; null
 * without renders or a CPU record. CPU time counts only while a process runs, so this is the cost
 * of a frame whatever the hypervisor stole: the figure to compare across runs on a noisy VM.
 */
function chromiumPerRender(r) {
  const perS = rendersPerSecond(r);
  if (!(perS > 0) || !r.cpu.length) return null;
  return (1000 * chromiumShare(r)) / perS;
}

/** Chromium's CPU during a run (GPU process, renderers, the rest), as a share of one core. */
const chromiumShare = (r) => shareOf(r, 'Chromium GPU process') + shareOf(r, 'Chromium renderer') + shareOf(r, 'Chromium, other');

/** A run's share of one core used by `role` (cpuByRole's roles); 0 when not recorded. */
const shareOf = (r, role) => r.cpu.find((c) => c.role === role)?.share ?? 0;

const quantile = (sorted, q) => sorted[Math.min(sorted.length - 1, Math.max(0, Math.round(q * (sorted.length - 1))))];

function summarise(timestamps) {
  const gaps = timestamps.slice(1).map((t, i) => t - timestamps[i]);
  const sorted = [...gaps].sort((a, b) => a - b);
  const elapsed = timestamps[timestamps.length - 1] - timestamps[0];
  return {
    frames: gaps.length,
    median: quantile(sorted, 0.5),
    p95: quantile(sorted, 0.95),
    max: sorted[sorted.length - 1],
    fps: (1000 * gaps.length) / elapsed,
  };
}

/**
 * A page with nothing but a WebGL canvas where the editor's is (same CSS box), its drawing buffer
 * `size` (the smallest the editor's drags drew at), cleared once per animation frame that
 * follows a pointer move: the frame rate this browser reaches on this machine for a canvas that
 * changes with the pointer, with no scene, script or server work. The ceiling of the drags.
 */
async function openBareCanvas(browser, editorPage, size) {
  const box = await editorPage.evaluate(() => {
    const r = document.getElementById('viewport').getBoundingClientRect();
    return { left: r.left, top: r.top, width: r.width, height: r.height };
  });
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
  await page.setContent(`<!doctype html><body style="margin:0;background:#0b0e14">
<div id="viewport" data-frames="0" data-buffer-width="${size[0]}" data-buffer-height="${size[1]}">
<canvas id="c" width="${size[0]}" height="${size[1]}" style="position:absolute;left:${box.left}px;top:${box.top}px;width:${box.width}px;height:${box.height}px;image-rendering:pixelated"></canvas>
</div>
<script>
  // the editor's probes that recordInPage reads: its renders (data-frames) and buffer size
  const root = document.getElementById('viewport');
  const gl = document.getElementById('c').getContext('webgl2', { antialias: false });
  window.__jetfield = { shownRevision: null };
  let asked = false;
  addEventListener('pointermove', () => {
    if (asked) return;
    asked = true;
    requestAnimationFrame(() => {
      asked = false;
      gl.clearColor(0.06, 0.08, 0.11, 1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      root.dataset.frames = String(Number(root.dataset.frames) + 1);
    });
  });
</script></body>`);
  const input = await page.context().newCDPSession(page);
  return { page, input, from: [box.left + 0.5 * box.width, box.top + 0.5 * box.height], size: `${size[0]}x${size[1]}` };
}

/** The smallest drawing buffer ([width, height]) the rows' frames were drawn at. */
function smallestBuffer(rows) {
  const sizes = rows.flatMap((r) => r.buffers).filter((b) => /^\d+x\d+$/.test(b)).map((b) => b.split('x').map(Number));
  if (!sizes.length) throw new Error('--ceiling: the drags reported no drawing-buffer size');
  return sizes.reduce((a, b) => (b[0] * b[1] < a[0] * a[1] ? b : a));
}

/** In the page: rAF timestamps, the editor's renders, revisions shown and long tasks over `ms`. */
function recordInPage(ms) {
  return new Promise((resolve) => {
    const root = document.getElementById('viewport');
    const hook = window.__jetfield;
    const frames0 = Number(root.dataset.frames);
    const resizes0 = Number(root.dataset.resizes ?? 0);
    const shown = new Set();
    const buffers = new Set();
    let longTasks = 0;
    let longest = 0;
    const observer = new PerformanceObserver((list) => {
      for (const e of list.getEntries()) {
        longTasks += 1;
        longest = Math.max(longest, e.duration);
      }
    });
    try {
      observer.observe({ type: 'longtask', buffered: false });
    } catch {
      // not supported: counts stay 0
    }
    const stamps = [];
    const step = (now) => {
      stamps.push(now);
      shown.add(hook.shownRevision);
      buffers.add(root.dataset.bufferWidth ? `${root.dataset.bufferWidth}x${root.dataset.bufferHeight}` : 'not reported');
      if (now - stamps[0] < ms) requestAnimationFrame(step);
      else {
        observer.disconnect();
        resolve({ stamps, buffers: [...buffers], renders: Number(root.dataset.frames) - frames0, resizes: Number(root.dataset.resizes ?? 0) - resizes0, revisionsShown: shown.size, longTasks, longest });
      }
    };
    requestAnimationFrame(step);
  });
}

let tracesWritten = 0;

/** Start a Chrome trace (renderer, GPU process, compositor) of the page's browser. */
async function startTrace(page) {
  const cdp = await page.context().newCDPSession(page);
  const events = [];
  cdp.on('Tracing.dataCollected', ({ value }) => events.push(...value));
  const done = new Promise((resolve) => cdp.once('Tracing.tracingComplete', resolve));
  await cdp.send('Tracing.start', { categories: 'toplevel,gpu,cc,viz,blink,devtools.timeline,disabled-by-default-devtools.timeline', transferMode: 'ReportEvents' });
  return { cdp, events, done };
}

/** Stop it; self time of complete events ('X') summed by thread and name, and busy time per thread. */
async function stopTrace({ cdp, events, done }) {
  await cdp.send('Tracing.end');
  await done;
  if (process.env.TRACE_OUT) writeFileSync(`${process.env.TRACE_OUT}.${++tracesWritten}.json`, JSON.stringify(events));
  const names = new Map();
  for (const e of events) {
    if (e.ph === 'M' && e.name === 'thread_name') names.set(`${e.pid}:${e.tid}`, e.args.name);
    if (e.ph === 'M' && e.name === 'process_name') names.set(`${e.pid}`, e.args.name);
  }
  const label = (e) => `${names.get(`${e.pid}`) ?? e.pid} / ${names.get(`${e.pid}:${e.tid}`) ?? e.tid}`;
  // self time: an X event's duration minus its X children on the same thread
  const byThread = new Map();
  for (const e of events) if (e.ph === 'X' && e.dur !== undefined) {
    const k = `${e.pid}:${e.tid}`;
    if (!byThread.has(k)) byThread.set(k, []);
    byThread.get(k).push(e);
  }
  const totals = new Map();
  const busy = new Map();
  let t0 = Infinity;
  let t1 = -Infinity;
  for (const list of byThread.values()) {
    list.sort((a, b) => a.ts - b.ts || b.dur - a.dur);
    const stack = [];
    for (const e of list) {
      t0 = Math.min(t0, e.ts);
      t1 = Math.max(t1, e.ts + e.dur);
      while (stack.length && stack[stack.length - 1].end <= e.ts) stack.pop();
      const parent = stack[stack.length - 1];
      if (parent) parent.self -= e.dur;
      else busy.set(label(e), (busy.get(label(e)) ?? 0) + e.dur / 1000);
      const item = { e, end: e.ts + e.dur, self: e.dur };
      stack.push(item);
      item.key = `${label(e)}|${e.name}`;
      list.items = list.items ?? [];
      list.items.push(item);
    }
    for (const item of list.items ?? []) {
      const t = totals.get(item.key) ?? { count: 0, ms: 0 };
      t.count += 1;
      t.ms += item.self / 1000;
      totals.set(item.key, t);
    }
  }
  // what reached the screen: the display compositor's render passes (one per presented frame here)
  const presented = events.filter((e) => e.ph === 'X' && e.name === 'DirectRenderer::DrawRenderPass').length;
  const rows = [...totals.entries()].sort((a, b) => b[1].ms - a[1].ms).slice(0, 25)
    .map(([k, v]) => ({ thread: k.split('|')[0], event: k.split('|')[1], ...v }));
  const threads = [...busy.entries()].sort((a, b) => b[1] - a[1]).slice(0, 6).map(([thread, ms]) => ({ thread, ms }));
  return { rows, threads, presented, elapsed: (t1 - t0) / 1000 };
}

/** The 15 functions with the most self time in a DevTools CPU profile. */
function topFunctions(profile, count = 15) {
  const dt = new Map();
  profile.samples.forEach((id, i) => dt.set(id, (dt.get(id) ?? 0) + (profile.timeDeltas[i] ?? 0) / 1000));
  const byName = new Map();
  let total = 0;
  for (const node of profile.nodes) {
    const ms = dt.get(node.id) ?? 0;
    total += ms;
    const f = node.callFrame;
    const file = f.url ? f.url.split('/').pop() : '';
    const key = `${f.functionName || '(anonymous)'}|${file}${f.url ? `:${f.lineNumber + 1}` : ''}`;
    byName.set(key, (byName.get(key) ?? 0) + ms);
  }
  return [...byName.entries()]
    .sort((a, b) => b[1] - a[1])
    .slice(0, count)
    .map(([key, ms]) => ({ name: key.split('|')[0], where: key.split('|')[1], ms, share: ms / total }));
}

/**
 * Drag from `from` along a circle for `seconds`: press, moves at 60 per second of wall time sent
 * without waiting for each to be handled (a real mouse does not wait for frames either), release
 * where the last move went. Raw CDP input events, so the release is at the pointer's position.
 */
async function drag(cdp, from, seconds, button = 'left') {
  const [cx, cy] = from;
  const radius = 60;
  const buttons = { left: 1, right: 2, middle: 4 }[button];
  const mouse = (type, x, y, extra = {}) => cdp.send('Input.dispatchMouseEvent', { type, x, y, button, buttons, ...extra });
  await mouse('mouseMoved', cx, cy, { button: 'none', buttons: 0 });
  await mouse('mousePressed', cx, cy, { clickCount: 1 });
  const start = Date.now();
  const sent = [];
  let k = 0;
  let x = cx;
  let y = cy;
  while (Date.now() - start < seconds * 1000) {
    const t = (Date.now() - start) / 1000;
    const angle = 2 * Math.PI * 0.5 * t; // one turn every 2 s
    x = cx + radius * Math.sin(angle);
    y = cy + radius * (1 - Math.cos(angle)) * 0.6;
    sent.push(mouse('mouseMoved', x, y));
    k += 1;
    const next = start + (k * 1000) / 60;
    await new Promise((r) => setTimeout(r, Math.max(0, next - Date.now())));
  }
  await Promise.all(sent);
  await mouse('mouseReleased', x, y, { buttons: 0, clickCount: 1 });
  return k;
}

/** Pick `value` in the scene panel's "interactive resolution" list (the user's way). */
async function setResolution(page, value) {
  const row = page.locator('#scene-panel .tp-lblv').filter({ has: page.locator('.tp-lblv_l', { hasText: /^interactive resolution$/ }) });
  if ((await row.count()) === 0) {
    // an older build (JETFIELD_FRONTEND_DIST) without the setting draws at full size always
    if (value === 'full') return;
    throw new Error(`this frontend has no "interactive resolution" setting: only --resolutions full can be measured, not ${value}`);
  }
  await row.locator('select').selectOption(value);
  await page.waitForFunction((v) => document.getElementById('viewport').dataset.interactiveResolution === v, value);
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const scene = JSON.parse(readFileSync(join(ROOT, 'examples', `${args.preset}.json`), 'utf8'));
  // a preset made of generators only (the 3D ones) gets one particle to drag, at its bounds' centre
  let added = null;
  if (!scene.particles?.length) {
    const centre = scene.bounds.min.map((lo, i) => 0.5 * (lo + scene.bounds.max[i]));
    const velocity = centre.map((_, i) => (i === 0 ? 0.5 : 0));
    added = { id: 'bench-drag', position: centre, sigma: 0.5, order: 0, targetVelocity: velocity };
    scene.particles = [added];
  }
  // the build under test (frontend/dist, or JETFIELD_FRONTEND_DIST) and with --compare a second
  // one, each behind its own server (same backend), in pages of the same browser
  const builds = [{ label: 'A', dist: process.env.JETFIELD_FRONTEND_DIST ?? join(ROOT, 'frontend', 'dist'), port: args.port }];
  args.compare.forEach((dist, i) => builds.push({ label: String.fromCharCode(66 + i), dist, port: args.port + 1 + i }));
  // the Flow view panel's stored settings per build (null: its defaults)
  for (const build of builds)
    build.flowView = args.flowView ? FLOW_VIEW_ON : args.flowViewIn ? (args.flowViewIn.includes(build.label) ? FLOW_VIEW_ON : FLOW_VIEW_OFF) : null;
  // a server left running on a port would answer the health check for ours, which then dies
  for (const build of builds) {
    const taken = await fetch(`http://127.0.0.1:${build.port}/api/health`).then(() => true, () => false);
    if (taken) {
      console.error(`bench_drag: something already answers on port ${build.port}; stop it or pass another --port (a comparison uses --port and the next one)`);
      process.exit(2);
    }
  }
  for (const build of builds) {
    build.server = spawn(join(ROOT, '.venv/bin/python'), ['-m', 'app'], {
      cwd: ROOT,
      env: { ...process.env, PORT: String(build.port), JETFIELD_LOG_LEVEL: 'warning', JETFIELD_FRONTEND_DIST: build.dist },
      stdio: ['ignore', 'ignore', 'inherit'],
    });
  }
  const serverPids = builds.map((b) => b.server.pid);
  let browser;
  try {
    for (const build of builds) await waitForHealth(`http://127.0.0.1:${build.port}/api/health`, build.server);
    browser = await chromium.launch({
      executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium',
      headless: true,
      args: [
        '--no-sandbox',
        '--disable-gpu',
        '--disable-background-networking',
        '--disable-component-update',
        '--disable-sync',
        '--no-first-run',
        // as playwright.config.ts: WebGL on SwiftShader (Chromium refuses it otherwise without a GPU)
        '--use-angle=swiftshader',
        '--enable-unsafe-swiftshader',
      ],
    });
    const particle = scene.particles[0].position;
    /** The editor of `build` in a new page, the preset loaded and solved, its particle selected. */
    const openEditor = async (build) => {
      const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
      await page.addInitScript((text) => localStorage.setItem('jetfield.scene', text), JSON.stringify(scene));
      if (build.flowView) await page.addInitScript((text) => localStorage.setItem('jetfield.flowView', text), JSON.stringify(build.flowView));
      await page.goto(`http://127.0.0.1:${build.port}/`);
      await page.waitForFunction(() => window.__jetfield !== undefined);
      const ready = () => page.waitForFunction(() => document.getElementById('status')?.dataset.state === 'ready', null, { timeout: 120_000 });
      await ready();
      // where the particle is on screen now (the pan moves the view: a short one does not come back)
      const particleOnScreen = () => page.evaluate(([x, y, z]) => window.__jetfield.worldToClient(x, y, z ?? undefined), [particle[0], particle[1], particle[2] ?? null]);
      const from = await particleOnScreen();
      await page.keyboard.press('v');
      // select it first: the first press on an unselected particle only selects it in 3D
      await page.mouse.click(from[0], from[1]);
      await ready();
      return { ...build, page, ready, particleOnScreen, input: await page.context().newCDPSession(page) };
    };
    const editors = [];
    for (const build of builds) editors.push(await openEditor(build));
    const renderer = await editors[0].page.evaluate(() => {
      const gl = document.createElement('canvas').getContext('webgl2') ?? document.createElement('canvas').getContext('webgl');
      if (!gl) return 'no WebGL';
      const info = gl.getExtension('WEBGL_debug_renderer_info');
      return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    });
    // in a comparison each row names its build
    const named = (editor, name) => (args.compare.length ? `${editor.label}: ${name}` : name);

    const loadStart = os.loadavg();
    const rows = [];
    const measured = async (work) => {
      const before = cpuByRole(serverPids);
      const t0 = performance.now();
      const result = await work();
      return { ...result, cpu: cpuShares(before, cpuByRole(serverPids), (performance.now() - t0) / 1000) };
    };
    /**
     * A page may animate its dashes while idle (the default, and with --flow-view), so every page
     * but `editor` (all of them for null) stops its animation (the Flow view panel's "animate
     * dashes") while one is measured: an animating page beside it would be counted in its frames
     * and CPU. The measured page animates as it opened.
     */
    const animateRow = (page) => page.locator('#flow-view .tp-lblv').filter({ has: page.locator('.tp-lblv_l', { hasText: /^animate dashes$/ }) });
    for (const editor of editors) {
      const row = animateRow(editor.page);
      editor.animates = (await row.count()) === 0 ? null : await row.locator('input').isChecked();
    }
    const focus = async (editor) => {
      for (const other of editors) {
        if (other.animates === null) continue; // a build without the panel
        const row = animateRow(other.page);
        if ((await row.locator('input').isChecked()) !== (other === editor && other.animates)) await row.locator('label').click();
      }
    };
    for (const editor of editors) {
      await focus(editor);
      // someone was at the page: a pointer move over a corner of the view (no particle there)
      const corner = await editor.page.evaluate(() => {
        const r = document.getElementById('viewport').getBoundingClientRect();
        return [r.left + 12, r.top + 12];
      });
      await editor.input.send('Input.dispatchMouseEvent', { type: 'mouseMoved', x: corner[0], y: corner[1], button: 'none', buttons: 0 });
      const moved = Date.now();
      const idle = await measured(() => editor.page.evaluate(recordInPage, args.seconds * 1000));
      const run = 'idle (nothing changes)';
      rows.push({ name: named(editor, run), run, build: editor.label, ...summarise(idle.stamps), ...idle, moves: 0 });
      if (args.idleAfter === null) continue;
      await new Promise((r) => setTimeout(r, Math.max(0, moved + args.idleAfter * 1000 - Date.now())));
      const left = await measured(() => editor.page.evaluate(recordInPage, args.seconds * 1000));
      const late = `idle, ${args.idleAfter} s after the last input`;
      rows.push({ name: named(editor, late), run: late, build: editor.label, ...summarise(left.stamps), ...left, moves: 0 });
    }

    let profile = null;
    const traced = new Map();
    /** The page's frames (and the CPU by process) while the mouse drags from `start` with `button`. */
    const recordWhileDragging = async (editor, start, button) => {
      // the pointer onto the start first, and its hover drawn (the 3D gizmo's handle lights up, a
      // sharp frame at rest): the recording is of the drag, from its press
      await editor.input.send('Input.dispatchMouseEvent', { type: 'mouseMoved', x: start[0], y: start[1], button: 'none', buttons: 0 });
      await editor.page.evaluate(() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done))));
      return measured(async () => {
        const recording = editor.page.evaluate(recordInPage, args.seconds * 1000);
        const moves = await drag(editor.input, start, args.seconds, button);
        return { ...(await recording), moves };
      });
    };

    const runDrag = async (editor, name, resolution) => {
      const { page, ready } = editor;
      await setResolution(page, resolution);
      const first = editor === editors[0];
      const cdp = args.profile && first && !profile ? await page.context().newCDPSession(page) : null;
      if (cdp) {
        await cdp.send('Profiler.enable');
        await cdp.send('Profiler.start');
      }
      const tracing = args.trace && first && !traced.has(`${name}|${resolution}`) ? await startTrace(page) : null;
      const r = await recordWhileDragging(editor, await editor.particleOnScreen(), 'left');
      if (tracing) {
        traced.set(`${name}|${resolution}`, { name: `${name}, ${resolution}`, renders: r.renders, top: await stopTrace(tracing) });
      }
      if (cdp) {
        const raw = (await cdp.send('Profiler.stop')).profile;
        if (process.env.PROFILE_OUT) writeFileSync(process.env.PROFILE_OUT, JSON.stringify(raw));
        profile = topFunctions(raw);
      }
      const run = `${name}, interactive resolution ${resolution}${resolution === 'full' ? ' (off)' : ''}`;
      rows.push({ name: named(editor, run), run, build: editor.label, resolution, group: named(editor, name), ...summarise(r.stamps), ...r });
      await ready();
      // back to where it was (undo), so a second drag starts from the same scene
      await page.keyboard.press('Control+z');
      await ready();
    };
    // the renderer alone in the same page: a right-button pan redraws every frame, no new revision
    const runPan = async (editor) => {
      const { page } = editor;
      const panFrom = await page.evaluate(() => {
        const r = document.getElementById('viewport').getBoundingClientRect();
        return [r.left + 0.5 * r.width, r.top + 0.2 * r.height];
      });
      const revisionBeforePan = await page.evaluate(() => window.__jetfield.revision);
      const panTrace = args.trace && editor === editors[0] && !traced.has('pan') ? await startTrace(page) : null;
      const pan = await recordWhileDragging(editor, panFrom, 'right');
      if (panTrace) traced.set('pan', { name: 'pan the view', renders: pan.renders, top: await stopTrace(panTrace) });
      if ((await page.evaluate(() => window.__jetfield.revision)) !== revisionBeforePan) throw new Error('the pan changed the scene: it was meant to move the view only');
      const run = 'pan the view (right button): renders, no revision';
      rows.push({ name: named(editor, run), run, build: editor.label, ...summarise(pan.stamps), ...pan });
    };
    /** Arrows and tracers on (or off again) in `editor`'s scene panel. */
    const switchOverlays = async (editor) => {
      const { page } = editor;
      for (const label of ['arrows', 'tracers']) {
        const row = page.locator('#scene-panel .tp-lblv').filter({ has: page.locator('.tp-lblv_l', { hasText: new RegExp(`^${label}$`) }) });
        await row.locator('label').click();
      }
      await editor.ready().catch(() => undefined);
    };
    // every repeat runs each build's pan and drags in turn, so a change of the VM's speed hits all alike
    let bare = null;
    for (let i = 0; i < args.repeat; i++) {
      for (const editor of editors) {
        await focus(editor);
        await runPan(editor);
        for (const r of args.resolutions) await runDrag(editor, 'drag, live streamlines', r);
      }
      if (!args.ceiling) continue;
      // the bare canvas at the smallest buffer the editor's drags drew at (its interactive one)
      bare ??= await openBareCanvas(browser, editors[0].page, smallestBuffer(rows.filter((r) => r.resolution)));
      await focus(null);
      const drawn = await recordWhileDragging(bare, bare.from, 'left');
      const name = `bare WebGL canvas of ${bare.size}, cleared per pointer move: this browser's ceiling`;
      rows.push({ name, ...summarise(drawn.stamps), ...drawn, revisionsShown: 0 });
    }
    await focus(editors[0]);
    if (args.overlays) {
      // one build at a time: the tracers animate, and a page animating beside the measured one
      // would be counted in its frames and CPU
      for (const editor of editors) {
        await focus(editor);
        await switchOverlays(editor);
        const animated = await measured(() => editor.page.evaluate(recordInPage, args.seconds * 1000));
        rows.push({ name: named(editor, 'no drag, arrows + tracers on (animating)'), ...summarise(animated.stamps), ...animated, moves: 0 });
        for (let i = 0; i < args.repeat; i++) for (const r of args.resolutions) await runDrag(editor, 'drag, live streamlines + arrows + tracers', r);
        await switchOverlays(editor);
      }
    }
    const loadEnd = os.loadavg();
    const lines = await editors[0].page.evaluate(() => window.__jetfield.lastResult?.lines.length ?? 0);

    let commit = 'unknown';
    try {
      commit = execSync('git rev-parse --short HEAD', { cwd: ROOT }).toString().trim();
      const dirty = execSync('git status --porcelain -- frontend', { cwd: ROOT }).toString().trim();
      if (dirty) commit += ' (frontend has uncommitted changes)';
    } catch {
      // not a git checkout
    }
    const fmt = (x) => x.toFixed(1);
    const la = (l) => l.map((x) => x.toFixed(2)).join(' / ');
    console.log('### Dragging in the editor\n');
    console.log('`node bench/bench_drag.mjs' + process.argv.slice(2).map((a) => ` ${a}`).join('') + '`\n');
    console.log(`- date: ${new Date().toISOString().slice(0, 16).replace('T', ' ')} UTC`);
    console.log(`- machine: ${os.cpus().length} cores, ${os.cpus()[0]?.model ?? '?'}, ${(os.totalmem() / 2 ** 30).toFixed(0)} GiB`);
    console.log(`- load average ${la(loadStart)} (1 / 5 / 15 min) at start, ${la(loadEnd)} at the end`);
    console.log(`- browser: Chromium ${browser.version()}, headless, no GPU; WebGL renderer: ${renderer}${/swiftshader/i.test(renderer) ? ' (SwiftShader: software rendering on the CPU)' : ''}`);
    console.log(`- preset: examples/${args.preset}.json (${scene.dim}D, ${scene.particles.length} particles, ${scene.elements.length} elements)${added ? `, with a 0-jet added at the bounds' centre (${added.position.join(', ')}) to drag` : ''}; ${lines} streamlines at the end`);
    const served = builds.map((b) => `${args.compare.length ? `frontend ${b.label}` : 'frontend'} from ${b.dist}${b.flowView ? ` (Flow view ${b.flowView === FLOW_VIEW_ON ? 'all on' : 'all off'})` : ''}`);
    console.log(`- commit ${commit}; viewport 1000 x 700, device pixel ratio 1; ${served.join(', ')}${args.compare.length ? ' (same backend, a server each)' : ''}\n`);
    // ratio against the 'full' (feature off) drags of the same group, averaged over repeats
    const fullFps = (group) => {
      const base = rows.filter((r) => r.group === group && r.resolution === 'full');
      return base.length ? base.reduce((a, r) => a + r.fps, 0) / base.length : null;
    };
    console.log('| run | frames | frame time median | p95 | max | achieved fps | fps / full | editor renders (per s) | drawing buffers | canvas resizes | pointer moves | revisions shown | long tasks (> 50 ms), longest |');
    console.log('| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |');
    for (const r of rows) {
      const base = r.group ? fullFps(r.group) : null;
      const ratio = base ? `${(r.fps / base).toFixed(2)}` : '–';
      console.log(`| ${r.name} | ${r.frames} | ${fmt(r.median)} ms | ${fmt(r.p95)} ms | ${fmt(r.max)} ms | ${fmt(r.fps)} | ${ratio} | ${r.renders} (${fmt(rendersPerSecond(r))}) | ${r.buffers.join(', ')} | ${r.resizes} | ${r.moves} | ${r.revisionsShown} | ${r.longTasks}, ${fmt(r.longest)} ms |`);
    }
    if (rows.some((r) => r.cpu.length)) {
      console.log('\nCPU by process during each run (share of one core; the machine has ' + os.cpus().length + '):\n');
      const roles = ['server', 'Chromium GPU process', 'Chromium renderer', 'Chromium, other', 'bench client (node)'];
      const machine = ['machine: busy', 'machine: stolen by the hypervisor', 'machine: idle'];
      console.log(`| run | ${roles.join(' | ')} | these, total | ${machine.join(' | ')} | Chromium CPU per editor render |`);
      console.log(`| --- | ${[...roles, '', ...machine, ''].map(() => '---').join(' | ')} |`);
      for (const r of rows) {
        const share = (role) => shareOf(r, role);
        const pct = (x) => `${(100 * x).toFixed(0)} %`;
        const total = roles.reduce((a, role) => a + share(role), 0);
        const ms = chromiumPerRender(r);
        const perRender = ms !== null ? `${fmt(ms)} ms` : '–';
        console.log(`| ${r.name} | ${roles.map((role) => pct(share(role))).join(' | ')} | ${pct(total)} | ${machine.map((m) => pct(share(m))).join(' | ')} | ${perRender} |`);
      }
    }
    const mean = (xs) => (xs.length ? xs.reduce((a, x) => a + x, 0) / xs.length : NaN);
    for (const other of builds.slice(1)) {
      // the same run of A and this build, repeats averaged: the comparison measured in one process
      const X = other.label;
      console.log(`\n${X} against A (${args.repeat} repeat${args.repeat > 1 ? 's' : ''} each, interleaved; A: ${builds[0].dist}, ${X}: ${other.dist}):\n`);
      console.log(`| run | A: fps | ${X}: fps | ${X} / A | A: renders per s | ${X}: renders per s | A: Chromium CPU per render | ${X}: Chromium CPU per render | ${X} - A: CPU per render | A: Chromium CPU, share of a core | ${X}: Chromium CPU, share of a core |`);
      console.log('| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |');
      for (const run of [...new Set(rows.filter((r) => r.run).map((r) => r.run))]) {
        const of = (label) => rows.filter((r) => r.run === run && r.build === label);
        const [a, b] = [of('A'), of(X)];
        const fps = [mean(a.map((r) => r.fps)), mean(b.map((r) => r.fps))];
        const renders = [mean(a.map(rendersPerSecond)), mean(b.map(rendersPerSecond))];
        const cpu = [mean(a.map(chromiumPerRender).filter((x) => x !== null)), mean(b.map(chromiumPerRender).filter((x) => x !== null))];
        const ms = (x) => (Number.isFinite(x) ? `${fmt(x)} ms` : '–');
        const share = (list) => `${(100 * mean(list.map(chromiumShare))).toFixed(0)} %`;
        console.log(`| ${run} | ${fmt(fps[0])} | ${fmt(fps[1])} | ${(fps[1] / fps[0]).toFixed(2)} | ${fmt(renders[0])} | ${fmt(renders[1])} | ${ms(cpu[0])} | ${ms(cpu[1])} | ${ms(cpu[1] - cpu[0])} | ${share(a)} | ${share(b)} |`);
      }
    }
    const stolen = rows.filter((r) => shareOf(r, 'machine: stolen by the hypervisor') > STEAL_WARNING);
    if (stolen.length) {
      console.log(`\n**Warning**: the hypervisor took more than ${100 * STEAL_WARNING} % of a core from this VM during ${stolen.map((r) => `"${r.name}"`).join(', ')}: those rows measured a slower machine than the others and are not comparable with them; run again.`);
    }
    for (const { name, renders, top } of traced.values()) {
      console.log(`\nBusiest trace events during "${name}" (Chrome trace, self time summed per process / thread, top ${top.rows.length}):\n`);
      console.log('| process / thread | event | count | total | per editor render |');
      console.log('| --- | --- | --- | --- | --- |');
      for (const e of top.rows) console.log(`| ${e.thread} | ${e.event} | ${e.count} | ${fmt(e.ms)} ms | ${fmt(e.ms / Math.max(1, renders))} ms |`);
      console.log(`\nThread busy time over the ${fmt(top.elapsed / 1000)} s traced: ${top.threads.map((t) => `${t.thread} ${(100 * t.ms / top.elapsed).toFixed(0)} %`).join(', ')}.`);
      console.log(`Frames the display compositor drew (DirectRenderer::DrawRenderPass): ${top.presented}, ${fmt((1000 * top.presented) / top.elapsed)} per s, against ${renders} editor renders: what the user sees, where requestAnimationFrame also ticks when nothing changed.`);
    }
    if (profile) {
      console.log('\nTop functions by self time during the first drag (CPU profile):\n');
      console.log('| function | where | self time | share |');
      console.log('| --- | --- | --- | --- |');
      for (const f of profile) console.log(`| ${f.name} | ${f.where} | ${fmt(f.ms)} ms | ${(100 * f.share).toFixed(1)} % |`);
    }
    console.log(
      `\nFrame times are the gaps between requestAnimationFrame timestamps over ${args.seconds} s (the recorder itself keeps a frame loop running, so the idle row is the browser's own frame rate); achieved fps = frames / elapsed. Editor renders: frames the viewport drew (render on demand), in brackets per second: the rate of new pictures, what the user sees (a --trace run counts the same number of compositor frames), while requestAnimationFrame also ticks when nothing changed. fps / full: achieved fps over that of the drags with interactive resolution full (the feature off) in the same run. Drawing buffers: the canvas's drawing-buffer sizes seen at the frames of the run (CSS size 1000 x 700 minus the panels). Revisions shown: distinct revisions whose lines were on screen during the run. The server traces on the same 2 cores as the browser.`,
    );
  } finally {
    await browser?.close();
    for (const build of builds) build.server.kill('SIGTERM');
  }
}

main().catch((error) => {
  console.error(`bench_drag: ${error.message}`);
  process.exit(1);
});
