import {
  ArrowHelper,
  CircleGeometry,
  Color,
  Group,
  Mesh,
  MeshBasicMaterial,
  Vector3,
} from 'three';
import type { Particle } from '../model/scene';

const PARTICLE_COLOR = new Color(0xe0e6f0);
const SIGMA_COLOR = new Color(0x6f8fbf);

/** Particle glyphs: a faint disc of radius sigma, a dot at the centre, the momentum arrow. */
export class ParticleLayer {
  readonly object = new Group();
  private readonly dotGeometry = new CircleGeometry(1, 24);
  private readonly discGeometry = new CircleGeometry(1, 48);
  private readonly dotMaterial = new MeshBasicMaterial({ color: PARTICLE_COLOR });
  private readonly discMaterial = new MeshBasicMaterial({
    color: SIGMA_COLOR,
    transparent: true,
    opacity: 0.18,
    depthWrite: false,
  });

  constructor() {
    this.object.name = 'particles';
  }

  /** Rebuild the glyphs; `dotRadius` is in world units (a few pixels). */
  setParticles(particles: readonly Particle[], dotRadius: number): void {
    this.clear();
    for (const p of particles) {
      const [x, y] = p.position;
      const disc = new Mesh(this.discGeometry, this.discMaterial);
      disc.scale.setScalar(p.sigma);
      disc.position.set(x, y, -0.01);
      const dot = new Mesh(this.dotGeometry, this.dotMaterial);
      dot.scale.setScalar(dotRadius);
      dot.position.set(x, y, 0.01);
      this.object.add(disc, dot);
      const m = new Vector3(p.momentum[0], p.momentum[1], 0);
      const length = m.length();
      if (length > 0) {
        const arrow = new ArrowHelper(m.normalize(), new Vector3(x, y, 0.02), p.sigma, PARTICLE_COLOR, p.sigma * 0.3, p.sigma * 0.2);
        this.object.add(arrow);
      }
    }
  }

  get count(): number {
    return this.object.children.filter((c) => c instanceof Mesh && c.material === this.dotMaterial).length;
  }

  private clear(): void {
    for (const child of [...this.object.children]) {
      if (child instanceof ArrowHelper) child.dispose();
      this.object.remove(child);
    }
  }

  dispose(): void {
    this.clear();
    this.dotGeometry.dispose();
    this.discGeometry.dispose();
    this.dotMaterial.dispose();
    this.discMaterial.dispose();
  }
}
