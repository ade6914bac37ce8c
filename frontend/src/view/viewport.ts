import { Color, OrthographicCamera, Scene, WebGLRenderer } from 'three';
import type { Polyline } from '../api/types';
import { Emitter } from '../model/emitter';
import type { Bounds, Particle } from '../model/scene';
import { BoundsLayer } from './boundsLayer';
import { clientToWorld, fitFrustum, type Frustum, worldToClient } from './projection';
import { ParticleLayer } from './particleLayer';
import { StreamlineLayer, type StreamlineStats } from './streamlineLayer';

export interface ViewportEvents {
  /** The user clicked (no drag) at world point `position`. */
  place: { position: [number, number] };
  /** A frame was drawn. */
  rendered: { frame: number; drawnSegments: number };
}

const CLICK_SLOP_PX = 4;
const DOT_RADIUS_PX = 4;

/**
 * The 2D orthographic view. Renders on demand only (`requestRender`), never in a loop.
 * Publishes numeric probes on its root element after each frame:
 * data-line-count, data-vertex-count, data-drawn-segments, data-particle-count, data-frames.
 */
export class Viewport {
  readonly events = new Emitter<ViewportEvents>();
  private readonly renderer: WebGLRenderer;
  private readonly camera = new OrthographicCamera(-1, 1, 1, -1, -10, 10);
  private readonly scene = new Scene();
  private readonly boundsLayer = new BoundsLayer();
  private readonly particleLayer = new ParticleLayer();
  private readonly streamlineLayer = new StreamlineLayer();
  private readonly resizeObserver: ResizeObserver;
  private bounds: Bounds = { min: [-1, -1], max: [1, 1] };
  private particles: readonly Particle[] = [];
  private frustum: Frustum = { left: -1, right: 1, bottom: -1, top: 1 };
  private pendingFrame: number | null = null;
  private frames = 0;
  private drawnSegments = 0;
  private down: { x: number; y: number; id: number } | null = null;

  constructor(private readonly root: HTMLElement) {
    this.renderer = new WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.domElement.setAttribute('aria-label', 'field view: click to place the particle');
    root.appendChild(this.renderer.domElement);
    this.scene.background = new Color(0x10141c);
    this.camera.position.set(0, 0, 5);
    this.scene.add(this.boundsLayer.object, this.streamlineLayer.object, this.particleLayer.object);
    this.streamlineLayer.object.onAfterRender = () => {
      this.drawnSegments = this.streamlineLayer.current.segmentCount;
    };
    const canvas = this.renderer.domElement;
    canvas.addEventListener('pointerdown', this.onPointerDown);
    canvas.addEventListener('pointerup', this.onPointerUp);
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(root);
    this.resize();
  }

  get canvas(): HTMLCanvasElement {
    return this.renderer.domElement;
  }

  setBounds(bounds: Bounds): void {
    this.bounds = bounds;
    this.boundsLayer.setBounds(bounds);
    this.resize();
  }

  setParticles(particles: readonly Particle[]): void {
    this.particles = particles;
    this.particleLayer.setParticles(particles, this.worldPerPixel() * DOT_RADIUS_PX);
    this.root.dataset.particleCount = String(particles.length);
    this.requestRender();
  }

  setStreamlines(lines: readonly Polyline[]): StreamlineStats {
    const stats = this.streamlineLayer.setLines(lines);
    this.root.dataset.lineCount = String(stats.lineCount);
    this.root.dataset.vertexCount = String(stats.vertexCount);
    this.requestRender();
    return stats;
  }

  /** Client (page) coordinates of a world point on the canvas. */
  worldToClient(x: number, y: number): [number, number] {
    return worldToClient(x, y, this.canvas.getBoundingClientRect(), this.frustum);
  }

  /** Draw once on the next animation frame (many requests coalesce into one frame). */
  requestRender(): void {
    if (this.pendingFrame !== null) return;
    this.pendingFrame = requestAnimationFrame(() => {
      this.pendingFrame = null;
      this.render();
    });
  }

  dispose(): void {
    this.resizeObserver.disconnect();
    if (this.pendingFrame !== null) cancelAnimationFrame(this.pendingFrame);
    this.boundsLayer.dispose();
    this.particleLayer.dispose();
    this.streamlineLayer.dispose();
    this.renderer.dispose();
    this.canvas.remove();
  }

  private render(): void {
    this.drawnSegments = 0;
    this.renderer.render(this.scene, this.camera);
    this.frames += 1;
    this.root.dataset.drawnSegments = String(this.drawnSegments);
    this.root.dataset.frames = String(this.frames);
    this.events.emit('rendered', { frame: this.frames, drawnSegments: this.drawnSegments });
  }

  private resize(): void {
    const width = Math.max(1, this.root.clientWidth);
    const height = Math.max(1, this.root.clientHeight);
    this.renderer.setSize(width, height);
    this.frustum = fitFrustum(this.bounds.min, this.bounds.max, width / height);
    Object.assign(this.camera, this.frustum);
    this.camera.updateProjectionMatrix();
    this.particleLayer.setParticles(this.particles, this.worldPerPixel() * DOT_RADIUS_PX);
    this.requestRender();
  }

  private worldPerPixel(): number {
    return (this.frustum.right - this.frustum.left) / Math.max(1, this.root.clientWidth);
  }

  private readonly onPointerDown = (event: PointerEvent): void => {
    if (event.button !== 0) return;
    this.down = { x: event.clientX, y: event.clientY, id: event.pointerId };
  };

  private readonly onPointerUp = (event: PointerEvent): void => {
    const down = this.down;
    this.down = null;
    if (!down || down.id !== event.pointerId) return;
    if (Math.hypot(event.clientX - down.x, event.clientY - down.y) > CLICK_SLOP_PX) return;
    const rect = this.canvas.getBoundingClientRect();
    this.events.emit('place', { position: clientToWorld(event.clientX, event.clientY, rect, this.frustum) });
  };
}
