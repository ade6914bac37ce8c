#!/usr/bin/env node
/**
 * What one WebGL draw call costs this browser's GPU process (issue 5: 60 fps while dragging).
 *
 * On a machine without a GPU, Chromium runs WebGL on SwiftShader, in its GPU process, on the CPU.
 * This page draws, every animation frame, a clear and then N small line sets (48 vertices each,
 * a uniform changed between them as three.js does) into a canvas of the editor's interactive
 * drawing buffer (366 x 327 shown at 700 x 625), and reads the GPU process's CPU time from /proc
 * (bench/cpu.mjs) over --seconds for each N, the Ns taking turns in every repeat. The vertex and
 * pixel work is negligible, so the rise with N is the fixed cost per draw: the reason the editor draws each
 * layer as one object (view/guideLayer.ts, the particle dots in one point set, the move gizmo
 * hidden while it drags). The machine's stolen time (the hypervisor's) is printed per row.
 *
 *   node bench/bench_drawcalls.mjs [--counts 0,1,5,10,20] [--seconds 3] [--repeat 3]
 */
import os from 'node:os';
import { chromium } from '@playwright/test';
import { cpuByRole } from './cpu.mjs';

function parseArgs(argv) {
  const args = { counts: [0, 1, 5, 10, 20], seconds: 3, repeat: 3 };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--counts') args.counts = String(argv[++i]).split(',').map(Number);
    else if (a === '--seconds') args.seconds = Number(argv[++i]);
    else if (a === '--repeat') args.repeat = Number(argv[++i]);
    else {
      console.error(`unknown argument ${JSON.stringify(a)}; usage: node bench/bench_drawcalls.mjs [--counts 0,1,5,10,20] [--seconds 3] [--repeat 3]`);
      process.exit(2);
    }
  }
  const bad = args.counts.find((n) => !(Number.isInteger(n) && n >= 0));
  if (bad !== undefined) throw new Error(`--counts takes whole numbers >= 0, got ${bad}`);
  if (!(args.seconds > 0) || !(Number.isInteger(args.repeat) && args.repeat > 0)) throw new Error('--seconds must be > 0 and --repeat a whole number > 0');
  return args;
}

/** This script's Chromium GPU process and the hypervisor's stolen time so far, CPU seconds. */
function gpuAndStolen() {
  const roles = cpuByRole([]);
  return { gpu: roles.get('Chromium GPU process') ?? 0, stolen: roles.get('machine: stolen by the hypervisor') ?? 0 };
}

const PAGE = `<canvas id="c" width="366" height="327" style="width:700px;height:625px"></canvas><script>
const gl = document.getElementById('c').getContext('webgl2', { antialias: false });
const shader = (type, text) => { const s = gl.createShader(type); gl.shaderSource(s, text); gl.compileShader(s); return s; };
const program = gl.createProgram();
gl.attachShader(program, shader(gl.VERTEX_SHADER, '#version 300 es\\nin vec3 p; uniform float k; void main() { gl_Position = vec4(p.xy * 0.8 + k * 0.001, p.z, 1.0); }'));
gl.attachShader(program, shader(gl.FRAGMENT_SHADER, '#version 300 es\\nprecision highp float; out vec4 o; void main() { o = vec4(0.5, 0.6, 0.9, 1.0); }'));
gl.linkProgram(program);
gl.useProgram(program);
const k = gl.getUniformLocation(program, 'k');
const VERTICES = 48;
const data = new Float32Array(3 * VERTICES).map((_, i) => (i % 3 === 2 ? 0 : Math.sin(i * 1.7)));
gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
gl.enableVertexAttribArray(0);
gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
gl.enable(gl.DEPTH_TEST);
window.drawCalls = 0;
window.frames = 0;
const frame = () => {
  gl.clearColor(0.06, 0.08, 0.11, 1);
  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  for (let i = 0; i < window.drawCalls; i++) { gl.uniform1f(k, i); gl.drawArrays(gl.LINES, 0, VERTICES); }
  window.frames += 1;
  requestAnimationFrame(frame);
};
requestAnimationFrame(frame);
</script>`;

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
    await page.setContent(PAGE);
    const renderer = await page.evaluate(() => {
      const gl = document.getElementById('c').getContext('webgl2');
      const info = gl.getExtension('WEBGL_debug_renderer_info');
      return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    });
    if (!gpuAndStolen().gpu) throw new Error('no CPU time read for this script\'s Chromium GPU process (is this Linux, with /usr/bin/chromium?)');
    console.log(`- date: ${new Date().toISOString().slice(0, 16).replace('T', ' ')} UTC; ${os.cpus().length} cores; load average ${os.loadavg().map((l) => l.toFixed(2)).join(' / ')}`);
    console.log(`- WebGL renderer: ${renderer}\n`);
    console.log('| draw calls per frame | repeat | fps | GPU process CPU per frame | stolen by the hypervisor (share of a core) |');
    console.log('| --- | --- | --- | --- | --- |');
    for (let rep = 1; rep <= args.repeat; rep++) {
      for (const n of args.counts) {
        await page.evaluate((count) => { window.drawCalls = count; }, n);
        await page.waitForTimeout(300); // frames of the previous count out of the way
        const [f0, c0, t0] = [await page.evaluate(() => window.frames), gpuAndStolen(), performance.now()];
        await page.waitForTimeout(1000 * args.seconds);
        const [f1, c1, t1] = [await page.evaluate(() => window.frames), gpuAndStolen(), performance.now()];
        const seconds = (t1 - t0) / 1000;
        const frames = f1 - f0;
        if (frames === 0) throw new Error(`no frame drawn in ${seconds.toFixed(1)} s with ${n} draw calls (is the page hidden?)`);
        console.log(`| ${n} | ${rep} | ${(frames / seconds).toFixed(1)} | ${((1000 * (c1.gpu - c0.gpu)) / frames).toFixed(2)} ms | ${((100 * (c1.stolen - c0.stolen)) / seconds).toFixed(0)} % |`);
      }
    }
  } finally {
    await browser.close();
  }
}

main().catch((error) => {
  console.error(`bench_drawcalls: ${error.message}`);
  process.exit(1);
});
