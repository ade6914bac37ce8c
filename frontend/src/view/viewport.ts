import {
  Box3,
  Camera,
  Color,
  Object3D,
  OrthographicCamera,
  PerspectiveCamera,
  Plane,
  Raycaster,
  Scene,
  Vector2,
  Vector3,
  WebGLRenderer,
  MOUSE,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { TransformControls } from 'three/examples/jsm/controls/TransformControls.js';
import type { Polyline } from '../api/types';
import type { GizmoEvent } from '../interaction/gizmoDrag';
import type { PointerHandler, ViewportPointer } from '../interaction/pointer';
import type { ArrowSamples } from '../model/arrowGrid';
import { Emitter } from '../model/emitter';
import type { Element, Particle } from '../model/generated/scene';
import { ArrowLayer } from './arrowLayer';
import { VIEW_BACKGROUND } from './colormap';
import { ElementLayer } from './elementLayer';
import { FrameLayer } from './frameLayer';
import { type BoxBounds, GuideLayer } from './guideLayer';
import type { Frame } from './frames';
import type { GlyphToggles } from './glyphs';
import { ParticleLayer } from './particleLayer';
import type { InteractiveResolution } from '../model/viewSettings';
import { framePixelRatio, lineDetail, type ResolutionContext } from './interactiveResolution';
import { type CameraPose, frameBox } from './cameraFraming';
import { fitFrustum } from './projection';
import type { SegmentDetail } from './segments';
import { type SmokeImage, SmokeLayer } from './smokeLayer';
import { BackdropLayer } from './backdropLayer';
import { StreamlineLayer, type StreamlineStats } from './streamlineLayer';
import { TracerLayer } from './tracerLayer';
import { isSoftwareRenderer, webglRendererName } from './webglInfo';

/**
 * Run `work` when the page is idle (within a second at the latest), where the browser tells; soon
 * otherwise.
 */
const whenIdle = (work: () => void): number =>
  typeof requestIdleCallback === 'function'
    ? requestIdleCallback(work, { timeout: 1000 })
    : window.setTimeout(work, 50);
const cancelIdle = (handle: number): void =>
  typeof cancelIdleCallback === 'function'
    ? cancelIdleCallback(handle)
    : window.clearTimeout(handle);

/** Pointer travel (CSS px) after which a press counts as a moving gesture. */
const INTERACTION_SLOP_PX = 3;

export interface ViewportEvents {
  /** A frame was drawn. */
  rendered: { frame: number; drawnSegments: number };
  /** The 3D move gizmo: start (pointer down on it), move, end. */
  gizmo: GizmoEvent;
  /** The user moved the 3D camera (an orbit, pan or zoom ended). */
  camera: { pose: CameraPose };
}

export interface ViewContent {
  particles: readonly Particle[];
  selectedParticles: ReadonlySet<number>;
  generated: readonly Particle[];
  elements: readonly Element[];
  selectedElements: ReadonlySet<number>;
  draft: readonly (readonly number[])[];
}

/**
 * The field view: 2D (orthographic, pan with the right or middle button, wheel zoom) or 3D
 * (perspective, orbit with the left button, ground grid, axes, the drawing plane z = const and a
 * move gizmo). Renders on demand only (`requestRender`); a loop runs only while an animation is set
 * (`setAnimation`: the tracers, the smoke preview). Publishes numeric probes on its root after each
 * frame: data-line-count, data-vertex-count, data-drawn-segments, data-particle-count, data-frames,
 * data-dim, data-arrow-count, data-tracer-count, data-smoke (shown or not), data-animating,
 * data-resizes (canvas resizes), data-pixel-ratio, data-buffer-width, data-buffer-height,
 * data-buffer-changes (drawing-buffer size changes), data-interacting, data-interactive-resolution,
 * data-line-tolerance (the world tolerance the streamlines were simplified to, or 'full'),
 * data-line-stride (every how many lines one is drawn: 1, or more past the segment budget),
 * data-line-builds (sets of segments written, StreamlineLayer.builds), data-line-prepared (the
 * tolerance the lines shown sharp are also prepared at, or empty), and at start data-renderer (the
 * WebGL renderer) and data-antialias.
 *
 * While a gesture moves (a drag, an orbit or pan, the gizmo) frames are drawn at the interactive
 * resolution (view/interactiveResolution.ts); the frame after release is drawn at full size. The
 * drawing buffer is resized in the frame that draws into it, so nothing blank is ever shown, and
 * the canvas's CSS size never changes, so the page does not reflow. Frames drawn smaller draw the
 * streamlines simplified to within one of their pixels (interactiveResolution.lineDetail; on a
 * software renderer a thinned set within a segment budget), a set made beforehand when the page
 * is idle (prepareGestureDetail).
 */
export class Viewport {
  readonly events = new Emitter<ViewportEvents>();
  private readonly renderer: WebGLRenderer;
  private readonly scene = new Scene();
  private readonly ortho = new OrthographicCamera(-1, 1, 1, -1, -100, 100);
  private readonly perspective = new PerspectiveCamera(45, 1, 0.01, 500);
  private camera: Camera = this.ortho;
  private readonly controls: OrbitControls;
  private readonly gizmo: TransformControls;
  private readonly gizmoTarget = new Object3D();
  private readonly guideLayer = new GuideLayer();
  private readonly particleLayer = new ParticleLayer();
  private readonly elementLayer = new ElementLayer();
  /** Public for the flow view (view/flowView.ts): its colouring, dashes and depth cue. */
  readonly streamlineLayer = new StreamlineLayer();
  private readonly frameLayer = new FrameLayer();
  private readonly arrowLayer = new ArrowLayer();
  private readonly tracerLayer = new TracerLayer();
  private readonly smokeLayer = new SmokeLayer();
  private readonly backdropLayer = new BackdropLayer();
  /** The render loop's ticks by owner (the field overlay's tracers, the smoke preview). */
  private readonly animations = new Map<string, (dtSeconds: number) => void>();
  private lastTick: number | null = null;
  private readonly resizeObserver: ResizeObserver;
  private dim: 2 | 3 = 2;
  private bounds: BoxBounds = { min: [-1, -1], max: [1, 1] };
  /**
   * `bounds` as a box, for the nearest-point distance of every reduced frame (set with the bounds).
   */
  private readonly boundsBox = new Box3(new Vector3(-1, -1, 0), new Vector3(1, 1, 0));
  private planeZ = 0;
  private pendingFrame: number | null = null;
  private frames = 0;
  private drawnSegments = 0;
  private handler: PointerHandler | null = null;
  private gesture: { id: number; claimed: boolean; x: number; y: number } | null = null;
  /** The canvas's client rect, read again after a resize, a scroll or at a gesture's start. */
  private rect: DOMRect | null = null;
  private readonly cssSize = new Vector2(1, 1);
  /** WebGL on a CPU rasteriser (SwiftShader): no MSAA, fewer animation frames (view/flowView). */
  readonly softwareRendering: boolean;
  private readonly restPixelRatio: number;
  private interactiveMode: InteractiveResolution = 'auto';
  private interacting = false;
  private bufferChanges = 0;
  /** The idle callback that will prepare the next gesture's line detail (prepareGestureDetail). */
  private prepareHandle: number | null = null;

  constructor(private readonly root: HTMLElement) {
    // On a CPU rasteriser (SwiftShader in headless Chromium) MSAA made each frame several times
    // slower; no preserveDrawingBuffer either (snapshot() reads the canvas in the task that drew
    // it).
    const rendererName = webglRendererName();
    const software = isSoftwareRenderer(rendererName);
    root.dataset.renderer = rendererName;
    root.dataset.antialias = String(!software);
    this.softwareRendering = software;
    this.renderer = new WebGLRenderer({ antialias: !software });
    this.restPixelRatio = Math.min(window.devicePixelRatio || 1, 2);
    this.renderer.setPixelRatio(this.restPixelRatio);
    root.dataset.interactiveResolution = this.interactiveMode;
    const canvas = this.renderer.domElement;
    canvas.setAttribute('aria-label', 'field view');
    root.appendChild(canvas);
    this.scene.background = new Color(VIEW_BACKGROUND);
    this.scene.add(
      this.guideLayer.object,
      this.backdropLayer.object,
      this.smokeLayer.object,
      this.streamlineLayer.object,
      this.particleLayer.object,
      this.elementLayer.object,
      this.frameLayer.object,
      this.arrowLayer.object,
      this.tracerLayer.object,
      this.gizmoTarget,
    );
    this.streamlineLayer.object.onAfterRender = () => {
      this.drawnSegments = this.streamlineLayer.current.segmentCount;
    };
    // capture phase on the root: runs before the camera controls' own listeners on the canvas
    root.addEventListener('pointerdown', this.onDown, true);
    root.addEventListener('pointermove', this.onMove, true);
    root.addEventListener('pointerup', this.onUp, true);
    root.addEventListener('pointercancel', this.onUp, true);
    root.addEventListener('pointerleave', this.onLeave);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener('change', () => {
      // the camera moved under a pressed pointer: an orbit or pan is under way, even within the
      // slop (its first frames at full size drew every segment: 50-70 ms each on SwiftShader). A
      // click that jitters the camera by a pixel draws one such frame smaller, then a sharp one.
      if (this.gesture) this.setInteracting(true);
      this.requestRender();
    });
    // a zoom or orbit changes the detail the next gesture draws the lines at
    this.controls.addEventListener('end', () => {
      this.prepareGestureDetail();
      const pose = this.cameraPose();
      if (pose) this.events.emit('camera', { pose });
    });
    this.gizmo = new TransformControls(this.camera, canvas);
    this.gizmo.setSize(0.8);
    this.gizmo.enabled = false; // until something is attached (setGizmo)
    this.gizmo.addEventListener('change', () => this.requestRender());
    this.gizmo.addEventListener('dragging-changed', (e) => {
      const dragging = (e as unknown as { value: boolean }).value;
      // a press on a handle starts a drag: its first frame (the handle lit) is drawn at the
      // interactive resolution already, not with every segment at full size (50-70 ms on
      // SwiftShader)
      if (dragging) this.setInteracting(true);
      this.syncGizmoState();
      this.controls.enabled = !dragging;
      this.events.emit('gizmo', {
        phase: dragging ? 'start' : 'end',
        position: this.gizmoPosition(),
      });
    });
    this.gizmo.addEventListener('objectChange', () => {
      this.setInteracting(true);
      this.events.emit('gizmo', { phase: 'move', position: this.gizmoPosition() });
    });
    this.scene.add(this.gizmo.getHelper());
    this.resizeObserver = new ResizeObserver(() => this.resize(false));
    window.addEventListener('resize', this.forgetRect);
    window.addEventListener('scroll', this.forgetRect, true);
    this.resizeObserver.observe(root);
    this.setDimension(2, this.bounds);
  }

  get canvas(): HTMLCanvasElement {
    return this.renderer.domElement;
  }

  setPointerHandler(handler: PointerHandler): void {
    this.handler = handler;
  }

  /** Switch camera and helpers for a `dim` scene and fit `bounds` into view. */
  setDimension(dim: 2 | 3, bounds: BoxBounds): void {
    this.dim = dim;
    this.root.dataset.dim = String(dim);
    this.camera = dim === 2 ? this.ortho : this.perspective;
    this.controls.object = this.camera;
    this.gizmo.camera = this.camera;
    this.controls.enableRotate = dim === 3;
    this.controls.screenSpacePanning = true;
    this.controls.mouseButtons =
      dim === 2
        ? { LEFT: null as unknown as MOUSE, MIDDLE: MOUSE.PAN, RIGHT: MOUSE.PAN }
        : { LEFT: MOUSE.ROTATE, MIDDLE: MOUSE.DOLLY, RIGHT: MOUSE.PAN };
    this.setBounds(bounds);
  }

  setBounds(bounds: BoxBounds): void {
    this.bounds = bounds;
    const { min, max } = bounds;
    this.boundsBox.set(
      new Vector3(min[0], min[1], min[2] ?? 0),
      new Vector3(max[0], max[1], max[2] ?? 0),
    );
    this.guideLayer.set(this.dim, bounds, this.planeZ);
    this.resize(true);
  }

  /** The 3D camera's pose (null in 2D). */
  cameraPose(): CameraPose | null {
    if (this.dim !== 3) return null;
    const p = this.perspective.position;
    const t = this.controls.target;
    return { position: [p.x, p.y, p.z], target: [t.x, t.y, t.z] };
  }

  /** Put the 3D camera at `pose` (a saved one); nothing in 2D. */
  setCameraPose(pose: CameraPose): void {
    if (this.dim !== 3) return;
    this.perspective.position.set(...pose.position);
    this.controls.target.set(...pose.target);
    this.controls.update();
    this.requestRender();
  }

  /** The drawing plane z = `z` of the 3D view (where clicks add particles and control points). */
  setPlaneZ(z: number): void {
    this.planeZ = z;
    this.guideLayer.set(this.dim, this.bounds, z);
    this.requestRender();
  }

  get drawingPlaneZ(): number {
    return this.planeZ;
  }

  setContent(content: ViewContent): void {
    this.particleLayer.set(
      content.particles,
      content.selectedParticles,
      content.generated,
      this.dim,
    );
    this.elementLayer.set(content.elements, content.selectedElements, content.draft);
    this.root.dataset.particleCount = String(content.particles.length);
    this.root.dataset.generatedCount = String(content.generated.length);
    this.publishGlyphs();
  }

  /** Which particle glyphs are drawn (dots, sigma discs, momentum arrows). */
  setGlyphToggles(toggles: GlyphToggles): void {
    this.particleLayer.setToggles(toggles);
    this.publishGlyphs();
  }

  /** The hovered particle and the inspected generated one: drawn in full (ParticleLayer). */
  setGlyphEmphasis(hovered: number | null, generated: number | null): void {
    this.particleLayer.setEmphasis(hovered, generated);
    this.root.dataset.hovered = hovered === null ? '' : String(hovered);
    this.publishGlyphs();
  }

  /** Probes data-glyph-dots, data-glyph-bodies, data-glyph-arrows: the glyphs drawn. */
  private publishGlyphs(): void {
    const drawn = this.particleLayer.drawn;
    this.root.dataset.glyphDots = String(drawn.dots);
    this.root.dataset.glyphBodies = String(drawn.bodies);
    this.root.dataset.glyphArrows = String(drawn.arrows);
    this.requestRender();
  }

  /** Draw local frames (T, N, B) with axes of the given lengths; empty hides them. */
  setFrames(frames: readonly Frame[], lengths: readonly number[]): void {
    this.frameLayer.set(frames, lengths);
    this.root.dataset.frameCount = String(frames.length);
    this.requestRender();
  }

  setStreamlines(lines: readonly Polyline[]): StreamlineStats {
    const stats = this.streamlineLayer.setLines(lines);
    this.root.dataset.lineCount = String(stats.lineCount);
    this.root.dataset.vertexCount = String(stats.vertexCount);
    this.requestRender();
    return stats;
  }

  /** Arrow glyphs (one InstancedMesh); null hides them. */
  setArrows(samples: ArrowSamples | null): void {
    this.arrowLayer.set(samples);
    this.root.dataset.arrowCount = String(this.arrowLayer.count);
    this.requestRender();
  }

  /** Add a layer of its own to the scene (the flow view's slice and trails). */
  addLayer(object: Object3D): void {
    this.scene.add(object);
    this.requestRender();
  }

  /** Tracer dots at (count, dim) `points` coloured by speed; null hides them. */
  setTracers(points: Float64Array | null, speeds?: Float64Array, maxSpeed = 0): void {
    this.tracerLayer.set(points, this.dim, speeds, maxSpeed);
    this.root.dataset.tracerCount = String(this.tracerLayer.count);
    this.requestRender();
  }

  /** The smoke preview's density (a 2D image or a 3D grid of points); null hides it. */
  setSmoke(image: SmokeImage | null, scale = 1): void {
    this.smokeLayer.set(image, scale);
    this.root.dataset.smoke = String(this.smokeLayer.visible);
    this.requestRender();
  }

  /** A loaded frame's density under the lines (app/frameBackdrop.ts); null hides it. */
  setBackdrop(image: SmokeImage | null, scale = 1): void {
    this.backdropLayer.set(image, scale);
    this.root.dataset.backdrop = String(this.backdropLayer.visible);
    this.requestRender();
  }

  /**
   * Call `tick(dt)` before every frame (a render loop) while set, one tick per `key`; once every
   * key is null the view goes back to rendering on demand.
   */
  setAnimation(tick: ((dtSeconds: number) => void) | null, key = 'field'): void {
    if (tick) this.animations.set(key, tick);
    else this.animations.delete(key);
    this.lastTick = null;
    this.root.dataset.animating = String(this.animations.size > 0);
    this.requestRender();
  }

  /** Drawing-buffer resolution while a gesture moves ('full': always the rest resolution). */
  setInteractiveResolution(mode: InteractiveResolution): void {
    this.interactiveMode = mode;
    this.root.dataset.interactiveResolution = mode;
    this.prepareGestureDetail();
  }

  /** Grid step of the 3D gizmo's moves (null: free). */
  setTranslationSnap(step: number | null): void {
    this.gizmo.setTranslationSnap(step);
  }

  /** Show the 3D move gizmo at `position`, or hide it (null, and always in 2D). */
  setGizmo(position: readonly number[] | null): void {
    if (position && this.dim === 3) {
      if (!this.gizmo.dragging)
        this.gizmoTarget.position.set(position[0], position[1], position[2] ?? 0);
      if (!this.gizmo.object) this.gizmo.attach(this.gizmoTarget);
    } else if (this.gizmo.object) {
      this.gizmo.detach();
    }
    this.syncGizmoState();
    this.requestRender();
  }

  /** Client (page) coordinates of a world point (z = 0 when missing). */
  worldToClient(p: readonly number[]): [number, number] {
    const v = new Vector3(p[0], p[1], p[2] ?? 0).project(this.camera);
    const rect = this.canvasRect();
    return [rect.left + ((v.x + 1) / 2) * rect.width, rect.top + ((1 - v.y) / 2) * rect.height];
  }

  /**
   * The world point under a client point on the drawing plane (z = 0 in 2D), `dim` coordinates;
   * null when parallel.
   */
  clientToPlane(clientX: number, clientY: number): number[] | null {
    const rect = this.canvasRect();
    const ndc = new Vector2(
      ((clientX - rect.left) / rect.width) * 2 - 1,
      1 - ((clientY - rect.top) / rect.height) * 2,
    );
    const ray = new Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const z = this.dim === 2 ? 0 : this.planeZ;
    const hit = ray.ray.intersectPlane(new Plane(new Vector3(0, 0, 1), -z), new Vector3());
    if (!hit) return null;
    return this.dim === 2 ? [hit.x, hit.y] : [hit.x, hit.y, z];
  }

  /** Draw once on the next animation frame (many requests coalesce into one frame). */
  requestRender(): void {
    if (this.pendingFrame !== null) return;
    this.pendingFrame = requestAnimationFrame((now) => {
      this.pendingFrame = null;
      if (this.animations.size > 0) {
        // dt from the previous animated frame, capped so a hidden tab does not jump
        const dt = this.lastTick === null ? 1 / 60 : Math.min(0.05, (now - this.lastTick) / 1000);
        this.lastTick = now;
        for (const tick of [...this.animations.values()]) tick(dt);
      }
      this.render();
      if (this.animations.size > 0) this.requestRender();
    });
  }

  /** Draw now and return the canvas as a PNG data URL. */
  snapshot(): string {
    this.render();
    return this.canvas.toDataURL('image/png');
  }

  dispose(): void {
    this.resizeObserver.disconnect();
    window.removeEventListener('resize', this.forgetRect);
    window.removeEventListener('scroll', this.forgetRect, true);
    if (this.pendingFrame !== null) cancelAnimationFrame(this.pendingFrame);
    if (this.prepareHandle !== null) cancelIdle(this.prepareHandle);
    this.controls.dispose();
    this.gizmo.dispose();
    this.guideLayer.dispose();
    this.particleLayer.dispose();
    this.elementLayer.dispose();
    this.frameLayer.dispose();
    this.arrowLayer.dispose();
    this.tracerLayer.dispose();
    this.smokeLayer.dispose();
    this.backdropLayer.dispose();
    this.streamlineLayer.dispose();
    this.renderer.dispose();
    this.canvas.remove();
  }

  /**
   * The gizmo's visibility, input and probe from whether it is attached and dragging, after either
   * changes. Drawn while attached, except while it drags (as Blender's move gizmo): the particle's
   * glyph shows the move, and its handles and helper lines were 19 of a drag frame's 29 draw
   * calls, each a fixed cost on SwiftShader (attach() shows it again, even mid-drag). Enabled while
   * attached only: its hover handler reads getBoundingClientRect on every pointer move, a forced
   * layout per move of a 2D drag; but kept on through a drag whose particle went away, so that the
   * release ends the drag (disabled, it ignores the release and stays dragging, refusing every
   * later drag).
   */
  private syncGizmoState(): void {
    const attached = this.gizmo.object !== undefined;
    this.gizmo.getHelper().visible = attached && !this.gizmo.dragging;
    this.gizmo.enabled = attached || this.gizmo.dragging;
    this.root.dataset.gizmo = !attached
      ? 'none'
      : this.gizmo.dragging
        ? 'hidden while dragging'
        : 'shown';
  }

  private gizmoPosition(): [number, number, number] {
    const p = this.gizmoTarget.position;
    return [p.x, p.y, p.z];
  }

  private render(): void {
    this.applyPixelRatio();
    const reduced = this.renderer.getPixelRatio() < this.restPixelRatio;
    const detail = reduced ? this.gestureLineDetail(this.canvas.height) : null;
    const drawn = this.streamlineLayer.setDetail(detail);
    this.root.dataset.lineTolerance = detail ? String(detail.tolerance) : 'full';
    this.root.dataset.lineStride = String(drawn.stride);
    this.drawnSegments = 0;
    this.renderer.render(this.scene, this.camera);
    this.frames += 1;
    this.root.dataset.drawCalls = String(this.renderer.info.render.calls);
    this.root.dataset.drawnSegments = String(this.drawnSegments);
    this.publishLineSets();
    this.root.dataset.frames = String(this.frames);
    this.events.emit('rendered', { frame: this.frames, drawnSegments: this.drawnSegments });
  }

  private publishLineSets(): void {
    this.root.dataset.lineBuilds = String(this.streamlineLayer.builds);
    this.root.dataset.linePrepared = String(this.streamlineLayer.preparedDetail?.tolerance ?? '');
  }

  private resolutionContext(): ResolutionContext {
    return {
      restPixelRatio: this.restPixelRatio,
      cssWidth: this.cssSize.x,
      cssHeight: this.cssSize.y,
      software: this.softwareRendering,
    };
  }

  /**
   * The frame's pixel ratio (interactive or rest); changing it resizes only the drawing buffer, not
   * the CSS box.
   */
  private applyPixelRatio(): void {
    const ratio = framePixelRatio(this.interactiveMode, this.interacting, this.resolutionContext());
    if (ratio !== this.renderer.getPixelRatio()) {
      this.renderer.setPixelRatio(ratio); // three.js: setSize(w, h, updateStyle = false)
      this.bufferChanges += 1;
      // a CPU compositor scales a smaller buffer up on every frame: nearest is the cheap sampling
      this.canvas.style.imageRendering =
        this.softwareRendering && ratio < this.restPixelRatio ? 'pixelated' : '';
    }
    const root = this.root.dataset;
    root.pixelRatio = String(this.renderer.getPixelRatio());
    root.bufferWidth = String(this.canvas.width);
    root.bufferHeight = String(this.canvas.height);
    root.bufferChanges = String(this.bufferChanges);
  }

  /**
   * Simplify the streamlines, when the page is idle, to the detail the next gesture's frames will
   * draw them at (the current camera, the interactive buffer), so that its first frame does not
   * (StreamlineLayer.prepareDetail). Nothing while a gesture is on or its frames are drawn sharp.
   * The editor asks once a set of lines is complete (not for every batch of one); the viewport
   * itself after a gesture, a zoom, a resize or a new interactive resolution.
   */
  prepareGestureDetail(): void {
    if (this.prepareHandle !== null) return;
    this.prepareHandle = whenIdle(() => {
      this.prepareHandle = null;
      if (this.interacting) return;
      // released, but the sharp frame not drawn yet (the lines are still at the gesture's detail)
      if (this.renderer.getPixelRatio() < this.restPixelRatio) {
        this.prepareGestureDetail();
        return;
      }
      const ratio = framePixelRatio(this.interactiveMode, true, this.resolutionContext());
      if (ratio >= this.restPixelRatio) return;
      // three.js sizes the buffer as floor(CSS size x ratio)
      const detail = this.gestureLineDetail(Math.floor(this.cssSize.y * ratio));
      if (detail) this.streamlineLayer.prepareDetail(detail);
      this.publishLineSets();
    });
  }

  /**
   * The streamlines' detail for a frame drawn into a buffer `bufferHeight` pixels high: one
   * function for the frame and for the idle preparation, so the prepared set is the one drawn.
   */
  private gestureLineDetail(bufferHeight: number): SegmentDetail | null {
    return lineDetail(this.worldPerBufferPixel(bufferHeight), this.softwareRendering);
  }

  /**
   * World size of one drawing-buffer pixel where the scene is nearest the camera: the 2D view's
   * scale, or in 3D the perspective's at the distance to the closest point of the bounds, for a
   * buffer `bufferHeight` pixels high.
   */
  private worldPerBufferPixel(bufferHeight: number): number {
    const height = Math.max(1, bufferHeight);
    if (this.camera === this.ortho)
      return (this.ortho.top - this.ortho.bottom) / this.ortho.zoom / height;
    const camera = this.perspective;
    const distance = Math.max(camera.near, this.boundsBox.distanceToPoint(camera.position));
    return (2 * distance * Math.tan((camera.fov * Math.PI) / 360)) / camera.zoom / height;
  }

  /**
   * A gesture started moving (true) or ended (false). Starting draws nothing by itself (a box
   * select changes no pixel of the canvas); the frames the gesture causes pick the resolution.
   * Ending redraws at full size if the last frame was drawn smaller.
   */
  private setInteracting(on: boolean): void {
    if (on === this.interacting) return;
    this.interacting = on;
    this.root.dataset.interacting = String(on);
    if (!on && this.renderer.getPixelRatio() !== this.restPixelRatio) this.requestRender();
    if (!on) this.prepareGestureDetail();
  }

  private resize(refit: boolean): void {
    const width = Math.max(1, this.root.clientWidth);
    const height = Math.max(1, this.root.clientHeight);
    this.root.dataset.resizes = String(Number(this.root.dataset.resizes ?? 0) + 1);
    this.rect = null;
    this.cssSize.set(width, height);
    const aspect = width / height;
    this.renderer.setSize(width, height);
    const { min, max } = this.bounds;
    const center = new Vector3(
      (min[0] + max[0]) / 2,
      (min[1] + max[1]) / 2,
      ((min[2] ?? 0) + (max[2] ?? 0)) / 2,
    );
    if (this.dim === 2) {
      const f = fitFrustum(min, max, aspect);
      const halfW = (f.right - f.left) / 2;
      const halfH = (f.top - f.bottom) / 2;
      Object.assign(this.ortho, { left: -halfW, right: halfW, bottom: -halfH, top: halfH });
      if (refit) {
        this.ortho.zoom = 1;
        this.ortho.position.set(center.x, center.y, 10);
        this.ortho.up.set(0, 1, 0);
        this.controls.target.set(center.x, center.y, 0);
      }
      this.ortho.updateProjectionMatrix();
    } else {
      this.perspective.aspect = aspect;
      if (refit) {
        // the whole box in view, whatever the window's shape
        const pose = frameBox(min, max, this.perspective.fov, aspect);
        this.perspective.up.set(0, 1, 0);
        this.perspective.position.set(...pose.position);
        this.controls.target.set(...pose.target);
        const reach = Math.hypot(...min.map((lo, i) => (max[i] ?? 0) - lo));
        this.perspective.far = Math.max(500, 20 * reach);
      }
      this.perspective.updateProjectionMatrix();
    }
    this.controls.update();
    this.requestRender();
    this.prepareGestureDetail(); // the buffer's size sets the detail
  }

  /**
   * getBoundingClientRect forces a layout when the page changed (the status line does on every
   * batch), and the pointer maps client points on every move: a drag reuses the rect read when
   * it started instead of laying the page out once per move.
   */
  private canvasRect(): DOMRect {
    this.rect ??= this.canvas.getBoundingClientRect();
    return this.rect;
  }

  private readonly forgetRect = (): void => {
    this.rect = null;
  };

  private pointer(event: PointerEvent): ViewportPointer {
    return {
      clientX: event.clientX,
      clientY: event.clientY,
      button: event.button,
      shiftKey: event.shiftKey,
      modKey: event.ctrlKey || event.metaKey,
    };
  }

  private readonly onDown = (event: PointerEvent): void => {
    if (event.target !== this.canvas || !this.handler) return;
    this.rect = null; // the page may have moved since: read once per gesture
    const onGizmo = this.gizmo.object !== undefined && this.gizmo.axis !== null;
    const claimed = !onGizmo && event.button === 0 && this.handler.down(this.pointer(event));
    this.gesture = {
      id: event.pointerId,
      claimed: claimed || onGizmo,
      x: event.clientX,
      y: event.clientY,
    };
    if (onGizmo) {
      this.controls.enabled = false; // the gizmo drags; the camera stays
      return;
    }
    if (claimed) {
      this.controls.enabled = false;
      this.canvas.setPointerCapture?.(event.pointerId);
    }
  };

  private readonly onMove = (event: PointerEvent): void => {
    if (!this.handler) return;
    const g = this.gesture;
    const own = !!g && g.id === event.pointerId;
    // a press that moves is a drag, orbit or pan (a click's jitter is not; but a camera that the
    // jitter moved marks the gesture itself, in the controls' change listener)
    if (own && Math.hypot(event.clientX - g.x, event.clientY - g.y) > INTERACTION_SLOP_PX)
      this.setInteracting(true);
    this.handler.move(this.pointer(event), own && g.claimed);
  };

  /** Nothing stays lit under a pointer that left: the hovered particle, the gizmo's handle. */
  private readonly onLeave = (): void => {
    this.handler?.leave?.();
    if (this.gizmo.dragging || this.gizmo.axis === null) return;
    this.gizmo.axis = null;
    this.requestRender();
  };

  private readonly onUp = (event: PointerEvent): void => {
    const g = this.gesture;
    if (!g || g.id !== event.pointerId) return;
    this.gesture = null;
    this.setInteracting(false);
    if (g.claimed) this.controls.enabled = true;
    this.handler?.up(this.pointer(event), g.claimed);
  };
}
