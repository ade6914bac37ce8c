import {
  ArrowHelper,
  BufferAttribute,
  BufferGeometry,
  CircleGeometry,
  Color,
  DataTexture,
  Group,
  Mesh,
  MeshBasicMaterial,
  Points,
  PointsMaterial,
  SphereGeometry,
  Vector3,
} from 'three';
import type { Particle } from '../model/generated/scene';
import { glyphOf } from './glyphs';

const PLAIN = new Color(0xe0e6f0);
const POSITIVE = new Color(0xff5a4f);
const NEGATIVE = new Color(0x4f8dff);
const SELECTED = new Color(0xffb020);
const GENERATED = new Color(0x9aa5b8);
const ARROW = 0xe0e6f0;

/** A white disc on transparent (round point sprites instead of squares). */
function discTexture(size = 32): DataTexture {
  const data = new Uint8Array(size * size * 4);
  const r = size / 2;
  for (let j = 0; j < size; j++) {
    for (let i = 0; i < size; i++) {
      const d = Math.hypot(i + 0.5 - r, j + 0.5 - r);
      const o = 4 * (j * size + i);
      data.set([255, 255, 255, Math.round(255 * Math.min(1, Math.max(0, r - d)))], o);
    }
  }
  const texture = new DataTexture(data, size, size);
  texture.needsUpdate = true;
  return texture;
}

/**
 * Particle glyphs: a dot (red / blue by vorticity sign, orange when selected), a faint disc
 * (2D) or sphere (3D) of radius sigma, and the momentum / target velocity arrow.
 * Generated particles (from elements, as solved by the server) are drawn smaller and grey.
 */
export class ParticleLayer {
  readonly object = new Group();
  private readonly disc = new CircleGeometry(1, 48);
  private readonly sphere = new SphereGeometry(1, 16, 12);
  private readonly sigmaMaterial = new MeshBasicMaterial({ color: 0x6f8fbf, transparent: true, opacity: 0.14, depthWrite: false });
  private readonly sphereMaterial = new MeshBasicMaterial({ color: 0x6f8fbf, transparent: true, opacity: 0.06, depthWrite: false, wireframe: true });
  private readonly sprite = discTexture();
  private readonly dotMaterial = new PointsMaterial({ size: 10, sizeAttenuation: false, vertexColors: true, depthTest: false, map: this.sprite, transparent: true, alphaTest: 0.3 });
  private readonly smallMaterial = new PointsMaterial({ size: 7, sizeAttenuation: false, vertexColors: true, depthTest: false, map: this.sprite, transparent: true, alphaTest: 0.3 });

  constructor() {
    this.object.name = 'particles';
    this.object.renderOrder = 2;
  }

  set(particles: readonly Particle[], selected: ReadonlySet<number>, generated: readonly Particle[], dim: 2 | 3): void {
    this.clear();
    const colors: Color[] = [];
    particles.forEach((p, i) => {
      const g = glyphOf(p);
      colors.push(selected.has(i) ? SELECTED : g.spin > 0 ? POSITIVE : g.spin < 0 ? NEGATIVE : PLAIN);
      this.addBody(g.position, g.sigma, g.arrow, dim, 1);
    });
    this.object.add(this.points(particles.map((p) => glyphOf(p).position), colors, this.dotMaterial));
    const small = generated.map((p) => glyphOf(p));
    for (const g of small) this.addBody(g.position, g.sigma, g.arrow, dim, 0.6);
    this.object.add(
      this.points(
        small.map((g) => g.position),
        small.map((g) => (g.spin > 0 ? POSITIVE : g.spin < 0 ? NEGATIVE : GENERATED)),
        this.smallMaterial,
      ),
    );
  }

  private addBody(position: [number, number, number], sigma: number, arrow: [number, number, number] | null, dim: 2 | 3, scale: number): void {
    const body = dim === 2 ? new Mesh(this.disc, this.sigmaMaterial) : new Mesh(this.sphere, this.sphereMaterial);
    body.scale.setScalar(sigma);
    body.position.set(position[0], position[1], dim === 2 ? -0.01 : position[2]);
    this.object.add(body);
    if (arrow) {
      const dir = new Vector3(...arrow).normalize();
      const length = sigma * scale;
      const helper = new ArrowHelper(dir, new Vector3(...position), length, ARROW, length * 0.3, length * 0.2);
      this.object.add(helper);
    }
  }

  private points(positions: readonly [number, number, number][], colors: readonly Color[], material: PointsMaterial): Points {
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(new Float32Array(positions.flat()), 3));
    geometry.setAttribute('color', new BufferAttribute(new Float32Array(colors.flatMap((c) => [c.r, c.g, c.b])), 3));
    const points = new Points(geometry, material);
    points.frustumCulled = false;
    points.renderOrder = 3;
    return points;
  }

  private clear(): void {
    for (const child of [...this.object.children]) {
      if (child instanceof ArrowHelper) child.dispose();
      if (child instanceof Points) child.geometry.dispose();
      this.object.remove(child);
    }
  }

  dispose(): void {
    this.clear();
    for (const g of [this.disc, this.sphere]) g.dispose();
    this.sprite.dispose();
    for (const m of [this.sigmaMaterial, this.sphereMaterial, this.dotMaterial, this.smallMaterial]) m.dispose();
  }
}
