/**
 * Composition root: the only place that creates the document, the session, the views, the tools,
 * the panels and the dialogs, and wires them to each other. What each part does is in its own
 * module; this file only connects them, in the order their listeners must run.
 */
import './style.css';
import { SessionClient, sessionUrl } from './api/session';
import { SceneDrawing } from './app/sceneDrawing';
import { FrameBackdrop } from './app/frameBackdrop';
import { SessionPresenter } from './app/sessionPresenter';
import { DynamicsPlayer } from './app/dynamicsPlayer';
import { DynamicsClient } from './api/dynamicsClient';
import { TimelinePanel } from './panels/timelinePanel';
import { MotionParticlesLayer } from './view/motionParticlesLayer';
import { BrushRecorder } from './app/brushRecorder';
import { FlowGridDriver } from './app/flowGridDriver';
import { FlowGridLayer } from './view/flowGridLayer';
import { SMOKE_HINT, SmokePreview } from './app/smokePreview';
import { showToolFeedback } from './app/toolFeedback';
import { DeformationsClient } from './api/deformationsClient';
import { mountDialogs } from './dialogs';
import { FramePanel } from './dialogs/frame/framePanel';
import { EditorController, type Tool, type ViewGeometry } from './interaction/editorController';
import { CameraMemory } from './interaction/cameraMemory';
import { GeneratedPick } from './interaction/generatedPick';
import { GizmoDrag } from './interaction/gizmoDrag';
import { listenForShortcuts } from './interaction/keyboard';
import { SnapSettings } from './interaction/snapping';
import { Autosave } from './model/autosave';
import { ReplaceSceneCommand } from './model/commands/replaceScene';
import { EditorDocument, emptyScene, type JetfieldScene } from './model/document';
import { WeightMemory } from './model/gradientWeights';
import { History } from './model/history';
import { ViewSettings } from './model/viewSettings';
import { FlowViewSettings } from './model/flowViewSettings';
import { FlowViewPanel } from './panels/flowViewPanel';
import { mountPanels } from './panels';
import { installTestHook } from './testHook';
import { FieldOverlay } from './view/fieldOverlay';
import { FlowView, withTrails } from './view/flowView';
import { HelpOverlay } from './view/helpOverlay';
import { FlowLegend } from './view/legend';
import { ReportView } from './view/reportView';
import { SelectionBox } from './view/selectionBox';
import { StatusView } from './view/statusView';
import { Toolbar } from './view/toolbar';
import { Viewport } from './view/viewport';

// no maxLines: the server's default (200, or its JETFIELD_MAX_LINES if lower) is never refused
const SESSION_SETTINGS = { seed: 0 };
const START_BOUNDS_2D: JetfieldScene['bounds'] = { min: [-3, -2], max: [3, 2] };

function element(id: string): HTMLElement {
  const el = document.getElementById(id);
  if (!el) throw new Error(`missing #${id} in index.html`);
  return el;
}

/** The viewport's mapping of points, in the document's dimension (for the pointer tools). */
const sceneGeometry = (viewport: Viewport, doc: EditorDocument): ViewGeometry => ({
  worldToClient: (p) => viewport.worldToClient(p),
  clientToPlane: (x, y) => viewport.clientToPlane(x, y),
  get dim() {
    return doc.scene.dim;
  },
});

function start(): void {
  const status = new StatusView(element('status'));
  const report = new ReportView(element('report'));
  const legend = new FlowLegend(element('legend'));
  const help = new HelpOverlay(element('help'));
  const doc = new EditorDocument(emptyScene(2, START_BOUNDS_2D));
  const history = new History();
  const session = new SessionClient({ url: sessionUrl(location), settings: SESSION_SETTINGS });
  let viewport: Viewport;
  try {
    viewport = new Viewport(element('viewport'));
  } catch (error) {
    status.show('error', `WebGL is not available in this browser: ${(error as Error).message}`);
    return;
  }
  const viewSettings = new ViewSettings(localStorage);
  viewport.setInteractiveResolution(viewSettings.interactiveResolution);
  viewSettings.events.on('changed', (view) =>
    viewport.setInteractiveResolution(view.interactiveResolution),
  );
  const snap = new SnapSettings();
  snap.events.on('changed', () => viewport.setTranslationSnap(snap.active));
  const flowSettings = new FlowViewSettings(localStorage);
  const flowView = new FlowView(viewport, element('viewport'), flowSettings, legend);
  new FlowViewPanel(element('flow-view'), doc, flowSettings);
  const overlay = new FieldOverlay(withTrails(viewport, flowView));
  const smoke = new SmokePreview(viewport);
  const backdrop = new FrameBackdrop(viewport);
  const weights = new WeightMemory();
  const controller = new EditorController(doc, history, sceneGeometry(viewport, doc), { snap });
  viewport.setPointerHandler(controller);
  const motion: { panel?: TimelinePanel } = {}; // built below, once notify exists
  // the drawing follows each change before the presenter sends it to the session
  const drawing = new SceneDrawing(doc, viewport, controller);
  const showGlyphs = () => {
    viewport.setGlyphToggles(viewSettings.glyphs);
    drawing.setShowFrames(viewSettings.glyphs.frames);
  };
  showGlyphs();
  viewSettings.events.on('changed', showGlyphs);
  // the hovered particle and the picked generated one are drawn in full
  const pick = new GeneratedPick(doc);
  let hovered: number | null = null;
  const emphasise = () => viewport.setGlyphEmphasis(hovered, pick.picked?.index ?? null);
  controller.events.on('hover', ({ index }) => {
    hovered = index;
    emphasise();
  });
  controller.events.on('generated', (target) => pick.pick(target));
  pick.events.on('changed', emphasise);
  const presenter = new SessionPresenter(doc, session, {
    status,
    report,
    legend: flowView.legendTarget,
    lines: flowView,
    field: {
      setSolved: (solved) => {
        overlay.setSolved(solved);
        flowView.setSolved(solved);
        smoke.setSolved(solved);
        backdrop.setSolved(solved);
        motion.panel?.setDesigned(solved?.particles ?? []);
      },
    },
    showGenerated: (particles) => {
      drawing.setGenerated(particles);
      drawing.redraw();
      pick.setSolved(particles);
    },
  });

  const setTool = (tool: Tool) => controller.setTool(tool);
  const toolbar = new Toolbar(element('toolbar'), {
    tool: setTool,
    undo: () => history.undo(),
    redo: () => history.redo(),
    help: () => help.toggle(),
  });
  const box = new SelectionBox(element('selection-box'), element('viewport'));
  showToolFeedback(controller, { toolbar, viewport: element('viewport'), status, box, drawing });
  history.events.on('changed', ({ canUndo, canRedo }) => toolbar.setHistory(canUndo, canRedo));
  const gizmo = new GizmoDrag(doc, history, (message) => status.show('warning', message));
  viewport.events.on('gizmo', (event) => gizmo.handle(event));

  const notify = (message: string, kind: 'info' | 'error' = 'info') =>
    status.show(kind === 'error' ? 'error' : 'idle', message);
  doc.events.on('changed', ({ scene }) => smoke.setScene(scene.dim, scene.bounds));
  controller.events.on('puff', ({ position }) => {
    if (!smoke.puff(position)) notify('A puff needs a point in the box.');
  });
  controller.events.on('tool', ({ tool }) => {
    if (tool === 'smoke') notify(SMOKE_HINT);
  });
  const onError = (message: string) => notify(message, 'error');
  const server = new DeformationsClient();
  const framePanel = new FramePanel(document, backdrop, { notify, server });
  element('side').append(framePanel.element);
  const motionDots = new MotionParticlesLayer();
  viewport.addLayer(motionDots.object);
  const gridLayer = new FlowGridLayer();
  viewport.addLayer(gridLayer.object);
  const player = new DynamicsPlayer({
    setSolved: (solved) => [overlay, flowView, smoke].forEach((v) => v.setSolved(solved)),
    setStreamlines: (lines) => flowView.setStreamlines(lines),
    setParticles: (positions) => (motionDots.set(positions), viewport.requestRender()),
    setAnimation: (tick) => viewport.setAnimation(tick && (() => tick()), 'motion'),
  });
  motion.panel = new TimelinePanel(document, doc, history, player, new DynamicsClient(), {
    notify,
    brush: (onStroke, onDraw) =>
      new BrushRecorder(element('viewport'), viewport, onStroke, undefined, onDraw),
    flowGrid: new FlowGridDriver(gridLayer, viewport, element('viewport')),
  });
  element('side').append(motion.panel.element);
  const replaceScene = (scene: JetfieldScene, label: string) =>
    history.execute(new ReplaceSceneCommand(doc, scene, { label }));
  const { finishCurve } = mountPanels(element('side'), doc, history, {
    weights,
    pick,
    setTool,
    takeDraft: () => controller.takeDraft(),
    onNew: (dim) => {
      replaceScene(emptyScene(dim, dim === 2 ? START_BOUNDS_2D : undefined), `New ${dim}D scene`);
      viewport.setDimension(dim, doc.scene.bounds); // framed afresh, even from the same box
    },
    onPlaneZ: (z) => {
      viewport.setPlaneZ(z);
      overlay.setPlaneZ(z);
      flowView.setPlaneZ(z);
    },
    onShowArrows: (show) => overlay.setArrowsEnabled(show),
    onShowTracers: (show) => overlay.setTracersEnabled(show),
    snap,
    view: viewSettings,
    onShowFrames: (show) => drawing.setShowFrames(show),
    smoke,
    onSmokeTool: () => setTool('smoke'),
    onError,
  });
  listenForShortcuts(window, { doc, history, controller, help, finishCurve, snap }, onError);

  presenter.showStartHint();
  const autosave = new Autosave(doc, localStorage, { onError, sidecar: weights.asSidecar() });
  const restored = autosave.restore();
  history.clear();
  const camera = new CameraMemory(localStorage);
  const savedPose = camera.recall(doc.scene);
  if (savedPose) viewport.setCameraPose(savedPose);
  viewport.events.on('camera', ({ pose }) => camera.save(doc.scene, pose));
  smoke.setScene(doc.scene.dim, doc.scene.bounds);
  if (restored.status === 'refused') notify(restored.message, 'error');
  window.addEventListener('pagehide', () => autosave.flush());

  const dialogs = mountDialogs(element('dialogs'), {
    getScene: () => doc.scene,
    replaceScene,
    setReadOnlyUntilEdited: (info) => {
      if (info)
        notify(`Preset ${info.presetId} (version ${info.version}): your edits make a new scene.`);
    },
    notify,
    captureThumbnail: async () => viewport.snapshot(),
    dynamicsBlend: () => motion.panel?.dynamicsBlend ?? 0,
    frameExport: {
      get currentFile() {
        return framePanel.currentFile;
      },
      get editTime() {
        return backdrop.editTime;
      },
    },
  });
  const empty = doc.scene.particles.length === 0 && doc.scene.elements.length === 0;
  // a share link opens its preset instead of the start gallery
  if (empty && restored.status !== 'restored' && !location.pathname.startsWith('/p/')) {
    dialogs.openGallery();
  }
  installTestHook({ doc, history, session, presenter, controller, viewport, overlay, snap, smoke });
}

start();
