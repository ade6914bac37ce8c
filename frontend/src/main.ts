/** Composition root: the only place that creates and wires models, API and views. */
import './style.css';
import { SessionClient, sessionUrl } from './api/session';
import type { SolveReport } from './api/sessionMessages';
import type { StreamlinesResult } from './api/types';
import { EditorController, type Tool } from './interaction/editorController';
import { runEditorAction } from './interaction/editorActions';
import { actionForKey, isTextEntry } from './interaction/shortcuts';
import { Autosave } from './model/autosave';
import { ReplaceSceneCommand } from './model/commands/replaceScene';
import { EditorDocument, emptyScene, type JetfieldScene, type Particle } from './model/document';
import { ParticleDrag } from './model/drag';
import { History } from './model/history';
import { WeightMemory } from './model/gradientWeights';
import { SnapSettings } from './interaction/snapping';
import { ViewSettings } from './model/viewSettings';
import { FieldOverlay } from './view/fieldOverlay';
import { GeneratorPanel } from './panels/generatorPanel';
import { InspectorPanel } from './panels/inspectorPanel';
import { ScenePanel } from './panels/scenePanel';
import { type DoneInfo, installTestHook, type SolveInfo } from './testHook';
import { HelpOverlay } from './view/helpOverlay';
import { SpeedLegend } from './view/legend';
import { ReadoutPacer } from './view/readoutPacer';
import { ReportView } from './view/reportView';
import { StatusView } from './view/statusView';
import { Toolbar } from './view/toolbar';
import { discreteFrames, type Frame, type V3 } from './view/frames';
import { Viewport } from './view/viewport';

const SESSION_SETTINGS = { maxLines: 200, seed: 0 };
const START_BOUNDS_2D: JetfieldScene['bounds'] = { min: [-3, -2], max: [3, 2] };

/** The dialogs module of frontend/src/dialogs/index.ts (written separately; wired when present). */
interface DialogsModule {
  mountDialogs(
    root: HTMLElement,
    ctx: {
      getScene(): JetfieldScene;
      replaceScene(scene: JetfieldScene, label: string): void;
      setReadOnlyUntilEdited?(info: { presetId: string; version: number } | null): void;
      notify(message: string, kind?: 'info' | 'error'): void;
      captureThumbnail(): Promise<string | null>;
    },
  ): { dispose(): void; openGallery(): void };
}
const DIALOGS = import.meta.glob<DialogsModule>('./dialogs/index.ts');

function element(id: string): HTMLElement {
  const el = document.getElementById(id);
  if (!el) throw new Error(`missing #${id} in index.html`);
  return el;
}

function describeResult(result: StreamlinesResult): string {
  const base = `${result.lines.length} streamlines`;
  return result.warnings.length ? `${base} — ${result.warnings.join('; ')}` : base;
}

function hint(scene: JetfieldScene): string {
  const { min, max } = scene.bounds;
  const box = min.map((lo, i) => `${'xyz'[i]} ${lo}…${max[i]}`).join(', ');
  return `Click inside the box (${box}) to place a particle, or add a generator. ? lists the ` +
      `shortcuts.`;
}

const sameBounds = (a: JetfieldScene['bounds'], b: JetfieldScene['bounds']) =>
  JSON.stringify(a) === JSON.stringify(b);

function start(): void {
  const status = new StatusView(element('status'));
  const report = new ReportView(element('report'));
  const legend = new SpeedLegend(element('legend'));
  // during a drag the readouts show the newest numbers a few times a second (view/readoutPacer.ts)
  const reportPacer = new ReadoutPacer();
  const legendPacer = new ReadoutPacer();
  const clearReadouts = () => {
    reportPacer.cancel();
    legendPacer.cancel();
    legend.set([]);
    report.clear();
  };
  const help = new HelpOverlay(element('help'));
  const doc = new EditorDocument(emptyScene(2, START_BOUNDS_2D));
  const history = new History();
  const session = new SessionClient({
    url: sessionUrl(window.location),
    settings: SESSION_SETTINGS,
  });
  let lastResult: StreamlinesResult | null = null;
  let lastSolve: SolveInfo | null = null;
  let lastDone: DoneInfo | null = null;
  let shownRevision = -1;
  let solveReport: SolveReport | null = null;
  let generated: Particle[] = [];
  let shownDim = doc.scene.dim;
  let shownBounds = doc.scene.bounds;

  let viewport: Viewport;
  try {
    viewport = new Viewport(element('viewport'));
  } catch (error) {
    status.show('error', `WebGL is not available in this browser: ${(error as Error).message}`);
    return;
  }
  const viewSettings = new ViewSettings(window.localStorage);
  viewport.setInteractiveResolution(viewSettings.interactiveResolution);
  viewSettings.events.on('changed', ({ interactiveResolution }) =>
    viewport.setInteractiveResolution(interactiveResolution),
  );
  const snap = new SnapSettings();
  snap.events.on('changed', () => viewport.setTranslationSnap(snap.active));
  const overlay = new FieldOverlay(viewport);
  const weights = new WeightMemory();
  const controller = new EditorController(
    doc,
    history,
    {
      worldToClient: (p) => viewport.worldToClient(p),
      clientToPlane: (x, y) => viewport.clientToPlane(x, y),
      get dim() {
        return doc.scene.dim;
      },
    },
    { snap },
  );
  viewport.setPointerHandler(controller);
  viewport.setDimension(doc.scene.dim, doc.scene.bounds);

  const indexSet = (keys: readonly string[], selected: readonly string[]) =>
    new Set(keys.flatMap((k, i) => (selected.includes(k) ? [i] : [])));
  const redraw = () => {
    const { state, selection } = doc;
    viewport.setContent({
      particles: state.scene.particles,
      selectedParticles: indexSet(state.particleKeys, selection.particles),
      generated,
      elements: state.scene.elements,
      selectedElements: indexSet(state.elementKeys, selection.elements),
      draft: controller.draft,
    });
    const one = selection.particles.length === 1 ? selection.particles[0] : null;
    viewport.setGizmo(one && state.particleKeys.includes(one) ? doc.particle(one).position : null);
  };
  let showFrames = false;
  /**
   * Frames of the generated particles of each curve, circle and helix (estimated from their
   * positions).
   */
  const drawFrames = () => {
    const frames: Frame[] = [];
    const lengths: number[] = [];
    if (showFrames) {
      for (const e of doc.scene.elements) {
        if (e.type !== 'curve' && e.type !== 'circle' && e.type !== 'helix') continue;
        const own = generated.filter((p) => p.element === e.id);
        if (own.length < 2) continue;
        const points = own.map((p) => [p.position[0], p.position[1], p.position[2] ?? 0] as V3);
        const closed = e.type === 'circle' || (e.type === 'curve' && e.closed === true);
        discreteFrames(points, e.frame ?? 'frenet', closed).forEach((f, k) => {
          frames.push(f);
          lengths.push(0.6 * own[k].sigma);
        });
      }
    }
    viewport.setFrames(frames, lengths);
  };
  const setGenerated = (particles: Particle[]) => {
    generated = particles.filter((p) => p.element !== undefined);
    const keyOfId = new Map(doc.scene.elements.map((e, i) => [e.id, doc.state.elementKeys[i]]));
    controller.setGenerated(
      generated.flatMap((p) =>
        keyOfId.has(p.element!)
          ? [{ position: p.position, elementKey: keyOfId.get(p.element!)! }]
          : [],
      ),
    );
    drawFrames();
  };

  doc.events.on('changed', ({ scene, revision, gestureStep }) => {
    if (scene.dim !== shownDim) {
      shownDim = scene.dim;
      shownBounds = scene.bounds;
      viewport.setDimension(scene.dim, scene.bounds);
    } else if (!sameBounds(scene.bounds, shownBounds)) {
      shownBounds = scene.bounds;
      viewport.setBounds(scene.bounds);
    }
    redraw();
    if (scene.particles.length === 0 && scene.elements.length === 0) {
      session.skip(revision);
      lastResult = null;
      shownRevision = revision;
      setGenerated([]);
      redraw();
      viewport.setStreamlines([]);
      overlay.setSolved(null);
      clearReadouts();
      status.show('idle', hint(scene));
      return;
    }
    // a drag or slider step: the server shows its coarse pass and keeps its cores for the next step
    session.send(scene, revision, { interactive: gestureStep });
  });
  doc.events.on('selectionChanged', redraw);

  session.events.on('pending', () => {
    solveReport = null;
    // already tracing (a drag sends a revision per frame): keep the progress line, no flicker
    if (status.kind !== 'busy') status.show('busy', 'Tracing streamlines…');
  });
  session.events.on('solve', ({ revision, message }) => {
    solveReport = message.report;
    lastSolve = { revision, report: message.report, particles: message.particles as Particle[] };
    reportPacer.write(() => report.show(message.report), doc.gestureInProgress);
    setGenerated(lastSolve.particles);
    redraw();
    // only the newest revision's solve gets here, so the document's kernel and box are its own
    overlay.setSolved({
      particles: lastSolve.particles,
      dim: doc.scene.dim,
      a: doc.scene.kernel.a,
      bounds: doc.scene.bounds,
    });
  });
  // progressive: every batch redraws what has arrived so far (coarse lines, then the full set)
  session.events.on('lines', ({ revision, pass, lines }) => {
    shownRevision = revision;
    viewport.setStreamlines(lines);
    legendPacer.write(() => legend.set(lines), doc.gestureInProgress);
    status.show(
      'busy',
      `Tracing streamlines… ${lines.length} ${pass === 'coarse' ? 'preview ' : ''}lines so far`,
    );
  });
  session.events.on('done', ({ revision, message, lines }) => {
    const warnings = solveReport?.warnings ?? [];
    lastResult = {
      lines,
      warnings,
      solve: solveReport && solveReport.constrained > 0 ? solveReport : null,
    };
    lastDone = {
      revision,
      elapsedMs: message.elapsedMs,
      dropped: message.dropped,
      lines: message.lines,
    };
    shownRevision = revision;
    viewport.setStreamlines(lines);
    viewport.prepareGestureDetail(); // the finished set, for the next gesture's first frame
    legendPacer.write(() => legend.set(lines), doc.gestureInProgress);
    status.show('ready', describeResult(lastResult));
  });
  session.events.on('error', ({ revision, error }) => {
    lastResult = null;
    shownRevision = revision ?? shownRevision;
    viewport.setStreamlines([]);
    overlay.setSolved(null);
    clearReadouts();
    status.show('error', error.describe());
  });

  const toolbar = new Toolbar(element('toolbar'), {
    tool: (tool) => setTool(tool),
    undo: () => history.undo(),
    redo: () => history.redo(),
    help: () => help.toggle(),
  });
  const setTool = (tool: Tool) => controller.setTool(tool);
  controller.events.on('tool', ({ tool }) => {
    toolbar.setTool(tool);
    element('viewport').dataset.tool = tool;
    if (tool === 'curve')
      status.show(
        'idle',
        'Curve: click control points in the box, then Enter (or Finish curve) adds the curve; ' +
          'Esc ' +
          'cancels.',
      );
  });
  controller.events.on('draft', redraw);
  controller.events.on('hint', ({ message }) => status.show('idle', message));
  const box = element('selection-box');
  controller.events.on('box', ({ rect }) => {
    box.hidden = rect === null;
    if (!rect) return;
    const origin = element('viewport').getBoundingClientRect();
    Object.assign(box.style, {
      left: `${rect.left - origin.left}px`,
      top: `${rect.top - origin.top}px`,
      width: `${rect.right - rect.left}px`,
      height: `${rect.bottom - rect.top}px`,
    });
  });
  history.events.on('changed', ({ canUndo, canRedo }) => toolbar.setHistory(canUndo, canRedo));
  toolbar.setTool(controller.tool);

  let gizmoDrag: ParticleDrag | null = null;
  viewport.events.on('gizmo', ({ phase, position }) => {
    const key = doc.selection.particles.length === 1 ? doc.selection.particles[0] : null;
    if (phase === 'start' && key) gizmoDrag = ParticleDrag.begin(doc, [key]);
    else if (phase === 'move' && gizmoDrag) gizmoDrag.moveTo([position]);
    else if (phase === 'end' && gizmoDrag) {
      gizmoDrag.end(history); // pushes nothing if the particle went away meanwhile (drag.ts)
      gizmoDrag = null;
    }
  });

  const notify = (message: string, kind: 'info' | 'error' = 'info') =>
    status.show(kind === 'error' ? 'error' : 'idle', message);
  const newScene = (dim: 2 | 3) =>
    history.execute(
      new ReplaceSceneCommand(doc, emptyScene(dim, dim === 2 ? START_BOUNDS_2D : undefined), {
        label: `New ${dim}D scene`,
      }),
    );
  const generators = new GeneratorPanel(element('generators'), doc, history, {
    onDrawCurve: () => setTool('curve'),
    onFinishCurve: () => finishCurve(),
    onError: (message) => notify(message, 'error'),
  });
  const finishCurve = () => {
    generators.addCurve(controller.takeDraft());
    setTool('select');
  };
  new InspectorPanel(element('inspector'), doc, history, weights);
  new ScenePanel(element('scene-panel'), doc, history, {
    onNew: newScene,
    onPlaneZ: (z) => {
      viewport.setPlaneZ(z);
      overlay.setPlaneZ(z);
    },
    onShowArrows: (show) => overlay.setArrowsEnabled(show),
    onShowTracers: (show) => overlay.setTracersEnabled(show),
    snap,
    view: viewSettings,
    onShowFrames: (show) => {
      showFrames = show;
      drawFrames();
    },
    onError: (message) => notify(message, 'error'),
  });

  window.addEventListener('keydown', (event) => {
    if (isTextEntry(event.target)) return;
    const action = actionForKey(event);
    if (!action) return;
    event.preventDefault();
    try {
      runEditorAction(action, { doc, history, controller, help, finishCurve, snap });
    } catch (error) {
      notify((error as Error).message, 'error');
    }
  });

  status.show('idle', hint(doc.scene));
  const autosave = new Autosave(doc, window.localStorage, {
    onError: (message) => notify(message, 'error'),
    sidecar: {
      save: (d) => weights.toJSON(d.state.particleKeys),
      restore: (value, d) => weights.restore(value, d.state.particleKeys),
    },
  });
  const restored = autosave.restore();
  history.clear();
  if (restored.status === 'refused') notify(restored.message, 'error');
  window.addEventListener('pagehide', () => autosave.flush());

  const loadDialogs = DIALOGS['./dialogs/index.ts'];
  if (loadDialogs) {
    void loadDialogs().then(({ mountDialogs }) => {
      const dialogs = mountDialogs(element('dialogs'), {
        getScene: () => doc.scene,
        replaceScene: (scene, label) =>
          history.execute(new ReplaceSceneCommand(doc, scene, { label })),
        setReadOnlyUntilEdited: (info) => {
          if (info)
            notify(
              `Preset ${info.presetId} (version ${info.version}): your edits make a new scene.`,
            );
        },
        notify,
        captureThumbnail: async () => viewport.snapshot(),
      });
      const empty = doc.scene.particles.length === 0 && doc.scene.elements.length === 0;
      if (empty && restored.status !== 'restored' && !window.location.pathname.startsWith('/p/'))
        dialogs.openGallery();
    });
  }

  installTestHook({
    get scene() {
      return doc.scene;
    },
    get revision() {
      return doc.revision;
    },
    get lastResult() {
      return lastResult;
    },
    get lastSolve() {
      return lastSolve;
    },
    get shownRevision() {
      return shownRevision;
    },
    get lastDone() {
      return lastDone;
    },
    get ignoredMessages() {
      return session.ignored;
    },
    get tool() {
      return controller.tool;
    },
    get selection() {
      return doc.selection;
    },
    get undoCount() {
      return history.undoCount;
    },
    get redoCount() {
      return history.redoCount;
    },
    worldToClient: (x, y, z) => viewport.worldToClient(z === undefined ? [x, y] : [x, y, z]),
    get field() {
      return overlay.stats;
    },
    arrow: (k) => overlay.arrow(k),
    tracerPositions: () => overlay.tracerPositions(),
    get snap() {
      return { enabled: snap.enabled, step: snap.step };
    },
  });
}

start();
