/**
 * The field drawn from the browser's own evaluator (model/jetField.ts) over the server's solve:
 * arrow glyphs on a grid (2D: the box; 3D: the drawing plane) and animated tracer dots with the
 * trails of their last steps (model/tracerTrails.ts).
 * Arrows are sampled again only when the solved field, the plane or the toggle changes; the
 * tracers run a render loop only while they are switched on.
 */
import { sampleArrows, type ArrowSamples } from '../model/arrowGrid';
import { type FieldParticle, JetField } from '../model/jetField';
import { TracerSwarm } from '../model/tracers';
import { TracerTrails } from '../model/tracerTrails';

/** Steps of a tracer's path its trail keeps (about 0.4 s of animation at 60 frames a second). */
const TRAIL_LENGTH = 24;

export interface OverlayTarget {
  setArrows(samples: ArrowSamples | null): void;
  setTracers(points: Float64Array | null, speeds?: Float64Array, maxSpeed?: number): void;
  setAnimation(tick: ((dtSeconds: number) => void) | null): void;
  /** The dots' trails (view/flowView.ts); absent: none kept. */
  setTrails?(trails: TracerTrails | null, speeds?: ArrayLike<number>, maxSpeed?: number): void;
}

export interface SolvedField {
  readonly particles: readonly FieldParticle[];
  readonly dim: 2 | 3;
  readonly a: number;
  readonly bounds: { readonly min: readonly number[]; readonly max: readonly number[] };
}

export interface OverlayOptions {
  /** Arrows along the longer side of the box. */
  readonly along?: number;
  readonly tracers2D?: number;
  readonly tracers3D?: number;
  /** The fastest flow crosses at most this fraction of the box per second of animation. */
  readonly crossing?: number;
}

export interface OverlayStats {
  readonly arrows: number;
  readonly tracers: number;
  readonly tracerSteps: number;
  readonly respawned: number;
  /** Largest speed seen on the arrow grid and at the particles. */
  readonly maxSpeed: number;
  /** Field time per second of animation. */
  readonly timeScale: number;
  /** Arrow samples rebuilt so far (once per solve, plane move or toggle). */
  readonly arrowBuilds: number;
  /** Evaluators built so far (one per solve while an overlay is on, none while both are off). */
  readonly fieldBuilds: number;
}

export class FieldOverlay {
  private field: JetField | null = null;
  private solved: SolvedField | null = null;
  private swarm: TracerSwarm | null = null;
  private trails: TracerTrails | null = null;
  /** The dots' ages after the last step: one that went down was placed again. */
  private ages = new Float64Array(0);
  private arrows = false;
  private tracers = false;
  private planeZ = 0;
  private samples: ArrowSamples | null = null;
  private maxSpeed = 0;
  private timeScale = 1;
  private arrowBuilds = 0;
  private fieldBuilds = 0;

  constructor(
    private readonly target: OverlayTarget,
    private readonly options: OverlayOptions = {},
  ) {}

  /** The newest solved particles (null: nothing solved, e.g. an empty scene). */
  setSolved(solved: SolvedField | null): void {
    const sameBox =
      solved &&
      this.solved &&
      solved.dim === this.solved.dim &&
      JSON.stringify(solved.bounds) === JSON.stringify(this.solved.bounds);
    this.solved = solved;
    // made when an overlay is on (refresh): with both off, a drag's solves do not build one each
    // (one made while an overlay was on is kept until the next solve)
    this.field = null;
    // new box: the dots start again; same box: they flow on in the new field
    if (!sameBox) {
      this.swarm = null;
      this.trails = null;
    }
    this.refresh();
  }

  setPlaneZ(z: number): void {
    if (z === this.planeZ) return;
    this.planeZ = z;
    if (this.solved?.dim === 3) this.refresh();
  }

  setArrowsEnabled(on: boolean): void {
    this.arrows = on;
    this.refresh();
  }

  setTracersEnabled(on: boolean): void {
    this.tracers = on;
    if (!on) {
      this.swarm = null;
      this.trails = null;
    }
    this.refresh();
  }

  get stats(): OverlayStats {
    return {
      arrows: this.arrows && this.samples ? this.samples.count : 0,
      tracers: this.swarm?.count ?? 0,
      tracerSteps: this.swarm?.steps ?? 0,
      respawned: this.swarm?.respawned ?? 0,
      maxSpeed: this.maxSpeed,
      timeScale: this.timeScale,
      arrowBuilds: this.arrowBuilds,
      fieldBuilds: this.fieldBuilds,
    };
  }

  /** Arrow k as [x, y, z, ux, uy, uz] (test probe), or null. */
  arrow(k: number): number[] | null {
    const s = this.samples;
    if (!this.arrows || !s || k < 0 || k >= s.count) return null;
    return [...s.positions.subarray(3 * k, 3 * k + 3), ...s.vectors.subarray(3 * k, 3 * k + 3)];
  }

  /** A copy of the tracer positions, (count, dim) flattened (test probe). */
  tracerPositions(): number[] {
    return this.swarm ? Array.from(this.swarm.positions) : [];
  }

  private refresh(): void {
    const solved = this.solved;
    if (!this.field && solved && solved.particles.length > 0 && (this.arrows || this.tracers)) {
      this.field = new JetField(solved.particles, { dim: solved.dim, a: solved.a });
      this.fieldBuilds += 1;
    }
    const field = this.field;
    if (!field || !solved || (!this.arrows && !this.tracers)) {
      this.samples = null;
      this.target.setArrows(null);
      this.target.setTracers(null);
      this.target.setTrails?.(null);
      this.target.setAnimation(null);
      return;
    }
    this.samples = sampleArrows(field, {
      bounds: solved.bounds,
      along: this.options.along ?? 20,
      planeZ: solved.dim === 3 ? this.planeZ : 0,
    });
    this.arrowBuilds += 1;
    this.maxSpeed = Math.max(
      this.samples.maxSpeed,
      ...solved.particles.map((p) => Math.hypot(...field.velocityAt(p.position))),
    );
    const extent = Math.max(...solved.bounds.max.map((hi, i) => hi - solved.bounds.min[i]));
    const crossing = this.options.crossing ?? 0.25;
    this.timeScale = this.maxSpeed > 0 ? Math.min(1, (crossing * extent) / this.maxSpeed) : 1;
    this.target.setArrows(this.arrows ? this.samples : null);
    if (!this.tracers) {
      this.target.setTracers(null);
      this.target.setTrails?.(null);
      this.target.setAnimation(null);
      return;
    }
    this.swarm ??= new TracerSwarm({
      dim: solved.dim,
      bounds: solved.bounds,
      count: solved.dim === 2 ? (this.options.tracers2D ?? 300) : (this.options.tracers3D ?? 600),
      method: 'rk4',
      seed: 7,
    });
    if (this.trails?.count !== this.swarm.count || this.trails.dim !== solved.dim) {
      this.trails = new TracerTrails(solved.dim, this.swarm.count, TRAIL_LENGTH);
      this.ages = new Float64Array(this.swarm.count);
    }
    this.target.setAnimation((dt) => this.tick(dt));
  }

  private tick(dt: number): void {
    const { field, swarm } = this;
    if (!field || !swarm) return;
    swarm.step(field, dt * this.timeScale, dt);
    this.target.setTracers(swarm.positions, swarm.speeds, this.maxSpeed);
    const { trails, ages } = this;
    if (!trails || !this.target.setTrails) return;
    trails.record(swarm.positions, (k) => swarm.ages[k] < ages[k]);
    ages.set(swarm.ages);
    this.target.setTrails(trails, swarm.speeds, this.maxSpeed);
  }
}
