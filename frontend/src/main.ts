/** Composition root: the only place that creates and wires models, API and views. */
import './style.css';
import { ApiClient } from './api/client';
import { LatestRequest } from './api/latestRequest';
import type { StreamlinesResult } from './api/types';
import { PlaceParticleCommand, type ParticleTemplate } from './model/commands/placeParticle';
import { History } from './model/history';
import { containsPoint, createScene, type SceneDocument } from './model/scene';
import { SceneModel } from './model/sceneModel';
import { installTestHook } from './testHook';
import { StatusView } from './view/statusView';
import { Viewport } from './view/viewport';

const PARTICLE: ParticleTemplate = { sigma: 0.5, momentum: [1, 0] };

function element(id: string): HTMLElement {
  const el = document.getElementById(id);
  if (!el) throw new Error(`missing #${id} in index.html`);
  return el;
}

function describeResult(result: StreamlinesResult): string {
  const base = `${result.lines.length} streamlines`;
  return result.warnings.length ? `${base} — ${result.warnings.join('; ')}` : base;
}

function hint(scene: SceneDocument): string {
  const { min, max } = scene.bounds;
  return `Click inside the box (x ${min[0]}…${max[0]}, y ${min[1]}…${max[1]}) to place the particle. Ctrl+Z undoes.`;
}

function start(): void {
  const status = new StatusView(element('status'));
  const model = new SceneModel(createScene());
  const history = new History();
  const client = new ApiClient();
  const streamlines = new LatestRequest<SceneDocument, StreamlinesResult>((scene, signal) =>
    client.streamlines(scene, { signal }),
  );
  let lastResult: StreamlinesResult | null = null;

  let viewport: Viewport;
  try {
    viewport = new Viewport(element('viewport'));
  } catch (error) {
    status.show('error', `WebGL is not available in this browser: ${(error as Error).message}`);
    return;
  }
  viewport.setBounds(model.scene.bounds);
  viewport.setStreamlines([]);
  viewport.setParticles(model.scene.particles);
  status.show('idle', hint(model.scene));

  viewport.events.on('place', ({ position }) => {
    if (!containsPoint(model.scene.bounds, position)) {
      status.show('idle', hint(model.scene));
      return;
    }
    history.execute(new PlaceParticleCommand(model, position, PARTICLE));
  });

  model.events.on('changed', ({ scene, revision }) => {
    viewport.setParticles(scene.particles);
    if (scene.particles.length === 0) {
      streamlines.skip(revision);
      lastResult = null;
      viewport.setStreamlines([]);
      status.show('idle', hint(scene));
      return;
    }
    void streamlines.request(scene, revision);
  });

  streamlines.events.on('pending', () => status.show('busy', 'Tracing streamlines…'));
  streamlines.events.on('result', ({ value }) => {
    lastResult = value;
    viewport.setStreamlines(value.lines);
    status.show('ready', describeResult(value));
  });
  streamlines.events.on('error', ({ error }) => {
    lastResult = null;
    viewport.setStreamlines([]);
    status.show('error', error.describe());
  });

  window.addEventListener('keydown', (event) => {
    if (!(event.ctrlKey || event.metaKey) || event.key.toLowerCase() !== 'z') return;
    event.preventDefault();
    if (event.shiftKey) history.redo();
    else history.undo();
  });

  installTestHook({
    get scene() {
      return model.scene;
    },
    get revision() {
      return model.revision;
    },
    get lastResult() {
      return lastResult;
    },
    worldToClient: (x, y) => viewport.worldToClient(x, y),
  });
}

start();
