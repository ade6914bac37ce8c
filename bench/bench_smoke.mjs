#!/usr/bin/env node
/**
 * Steps per second of the smoke preview in Node: 2D (frontend/src/model/smoke.ts), for issue 22's
 * goal of 30 fps or more at 256^2, or 3D (model/smoke3d.ts, --dim 3, default 48^3). One step is
 * one animation frame of the preview (drawing not included).
 *
 * The model is plain TypeScript: each module is transpiled with the project's TypeScript into a
 * temporary folder (its relative imports too) and imported from there. The field is the
 * browser's own evaluator (model/jetField.ts) of 8 particles on a circle with tangential momenta
 * (a swirl over the whole box; in 3D also rising along y, as a tornado's core), sampled once; a
 * puff sits in it and the emitter is on, as in the editor.
 *
 *   node bench/bench_smoke.mjs [--dim 2|3] [--resolution 256|48] [--seconds 2] [--repeat 5]
 */
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import ts from 'typescript';

function parseArgs(argv) {
  const args = { dim: 2, resolution: 0, seconds: 2, repeat: 5 };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--dim') args.dim = Number(argv[++i]);
    else if (a === '--resolution') args.resolution = Number(argv[++i]);
    else if (a === '--seconds') args.seconds = Number(argv[++i]);
    else if (a === '--repeat') args.repeat = Number(argv[++i]);
    else {
      console.error(
        `unknown argument ${JSON.stringify(a)}; usage: node bench/bench_smoke.mjs ` +
          '[--dim 2|3] [--resolution 256|48] [--seconds 2] [--repeat 5]',
      );
      process.exit(2);
    }
  }
  if (args.dim !== 2 && args.dim !== 3) {
    console.error(`--dim must be 2 or 3, got ${args.dim}`);
    process.exit(2);
  }
  if (args.resolution === 0) args.resolution = args.dim === 2 ? 256 : 48;
  return args;
}

/** Write frontend/src/model/<name>.ts transpiled into `dir`, with its relative imports. */
function transpileModel(dir, name, done = new Set()) {
  if (done.has(name)) return;
  done.add(name);
  const source = readFileSync(new URL(`../frontend/src/model/${name}.ts`, import.meta.url), 'utf8');
  const { outputText } = ts.transpileModule(source, {
    compilerOptions: {
      module: ts.ModuleKind.ESNext,
      target: ts.ScriptTarget.ES2022,
      verbatimModuleSyntax: false,
    },
  });
  const output = outputText.replace(/from '\.\/([A-Za-z0-9]+)'/g, (_, dep) => {
    transpileModel(dir, dep, done);
    return `from './${dep}.mjs'`;
  });
  writeFileSync(join(dir, `${name}.mjs`), output);
}

/** Import frontend/src/model/<name>.ts, transpiled. */
async function importModel(dir, name) {
  transpileModel(dir, name);
  return import(pathToFileURL(join(dir, `${name}.mjs`)).href);
}

const args = parseArgs(process.argv.slice(2));
const dir = mkdtempSync(join(os.tmpdir(), 'bench-smoke-'));
try {
  const { SmokeGrid } = await importModel(dir, 'smoke');
  const { SmokeGrid3d } = await importModel(dir, 'smoke3d');
  const { JetField } = await importModel(dir, 'jetField');
  const three = args.dim === 3;
  const bounds = three ? { min: [-2, -2, -2], max: [2, 2, 2] } : { min: [-2, -2], max: [2, 2] };
  // a swirl in the x-y plane (3D: about y, in the x-z plane, and rising along y)
  const particles = Array.from({ length: 8 }, (_, k) => {
    const t = (2 * Math.PI * k) / 8;
    const [c, s] = [Math.cos(t), Math.sin(t)];
    return three
      ? { position: [c, 0, s], sigma: 0.6, momentum: [-s, 0.5, c] }
      : { position: [c, s], sigma: 0.6, momentum: [-s, c] };
  });
  const field = new JetField(particles, { dim: args.dim, a: 1 });
  const grid = three
    ? new SmokeGrid3d({ bounds, resolution: args.resolution })
    : new SmokeGrid({ bounds, resolution: args.resolution });
  let t0 = performance.now();
  grid.sampleVelocity(field);
  const coldMs = performance.now() - t0;
  t0 = performance.now();
  grid.sampleVelocity(field);
  const sampleMs = performance.now() - t0;
  const radius = three ? 0.2 : 0.12;
  const source = {
    position: three ? [1, 0, 0] : [1, 0],
    radius,
    amount: three ? (2 * Math.PI) ** 1.5 * radius ** 3 : 2 * Math.PI * radius ** 2,
  };
  grid.addPuff(source);
  grid.setEmitter(source);
  const dt = 1 / 60;
  for (let k = 0; k < 30; k++) grid.step(dt); // warm-up (JIT)
  const rates = [];
  for (let r = 0; r < args.repeat; r++) {
    let steps = 0;
    t0 = performance.now();
    let elapsed = 0;
    while (elapsed < args.seconds * 1000) {
      grid.step(dt);
      steps += 1;
      elapsed = performance.now() - t0;
    }
    rates.push((1000 * steps) / elapsed);
  }
  const sorted = [...rates].sort((a, b) => a - b);
  const median = sorted[Math.floor(sorted.length / 2)];
  const lines = [
    `node ${process.version}, ${os.cpus()[0]?.model ?? 'cpu'} x ${os.cpus().length}, ` +
      `load ${os.loadavg().map((x) => x.toFixed(2)).join(' ')}`,
    `grid ${grid.nx} x ${grid.ny}${three ? ` x ${grid.nz}` : ''}, velocity sampled from ${particles.length} particles in ` +
      `${sampleMs.toFixed(1)} ms (once per solve; the first, JIT cold: ${coldMs.toFixed(1)} ms)`,
    `steps/s per repeat (${args.seconds} s each): ${rates.map((x) => x.toFixed(0)).join(', ')}`,
    `median ${median.toFixed(0)} steps/s = ${(1000 / median).toFixed(2)} ms/step; ` +
      `${median >= 30 ? 'meets' : 'misses'} 30 steps/s`,
    `mass after ${grid.steps} steps: ${grid.total.toFixed(4)} (puff ${source.amount.toFixed(4)} ` +
      `+ emitter ${source.amount.toFixed(4)}/s)`,
  ];
  for (const line of lines) console.log(line);
} finally {
  rmSync(dir, { recursive: true, force: true });
}
