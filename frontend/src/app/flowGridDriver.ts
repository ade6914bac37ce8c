/**
 * The deformed grid's motion: a lattice (model/flowGrid.ts) over the scene box, or in 3D over
 * the box's rectangle on the drawing plane, advected by the field it is given on every frame of
 * the viewport's animation while running, drawn by view/flowGridLayer.ts. Publishes its state on
 * `root` for the browser tests: data-flow-grid ("shown" / "hidden") and data-flow-grid-moved
 * (the largest distance a vertex has moved since the last reset).
 */
import { FlowGrid } from '../model/flowGrid';
import { type FieldParticle, JetField } from '../model/jetField';
import type { FlowGridLayer } from '../view/flowGridLayer';
import type { Scenery } from './dynamicsPlayer';

export interface FlowGridScreen {
  requestRender(): void;
  setAnimation(tick: ((dtSeconds: number) => void) | null, key: string): void;
  /** z of the 3D drawing plane. */
  readonly drawingPlaneZ: number;
}

/** RK2 substeps are at most this long, so a slow frame does not overshoot a small sigma. */
const MAX_STEP = 1 / 60;

export class FlowGridDriver {
  private grid: FlowGrid | null = null;
  private field: JetField | null = null;
  private running = false;
  private readonly tick = (dt: number) => this.advance(dt);

  constructor(
    private readonly layer: FlowGridLayer,
    private readonly screen: FlowGridScreen,
    private readonly root: HTMLElement,
  ) {
    this.publish();
  }

  get shown(): boolean {
    return this.grid !== null;
  }

  /** A fresh, undeformed lattice over the scene's box, shown (and held still until running). */
  reset(scenery: Scenery): void {
    const { dim, bounds } = scenery;
    this.grid = new FlowGrid(bounds, dim, { z: this.screen.drawingPlaneZ });
    this.draw();
  }

  /** The particles whose field carries the lattice (null or none: it holds still). */
  setField(particles: readonly FieldParticle[] | null, scenery: Scenery): void {
    try {
      this.field =
        particles && particles.length > 0
          ? new JetField(particles, { dim: scenery.dim, a: scenery.a })
          : null;
    } catch {
      this.field = null; // an unsolved or half-edited particle: hold still until the next field
    }
  }

  /** Advect on every frame (true) or hold the lattice where it is (false). */
  setRunning(running: boolean): void {
    if (running === this.running) return;
    this.running = running;
    this.screen.setAnimation(running ? this.tick : null, 'flow grid');
  }

  hide(): void {
    this.setRunning(false);
    this.grid = null;
    this.field = null;
    this.draw();
  }

  private advance(dt: number): void {
    const { grid, field } = this;
    if (!grid || !field || field.dim !== grid.dim || !(dt > 0)) return;
    const steps = Math.ceil(dt / MAX_STEP);
    grid.advance(field, dt / steps, steps);
    this.draw();
  }

  private draw(): void {
    this.layer.set(this.grid);
    this.publish();
    this.screen.requestRender();
  }

  private publish(): void {
    const data = this.root.dataset;
    data.flowGrid = this.grid ? 'shown' : 'hidden';
    data.flowGridMoved = String(this.grid ? this.grid.maxDisplacement() : 0);
  }
}
