import {
  BufferAttribute,
  BufferGeometry,
  CircleGeometry,
  Color,
  ConeGeometry,
  DataTexture,
  DynamicDrawUsage,
  Group,
  InstancedMesh,
  LineBasicMaterial,
  LineSegments,
  Matrix4,
  MeshBasicMaterial,
  Points,
  PointsMaterial,
  Quaternion,
  Vector3,
  type Material,
} from 'three';
import type { Particle } from '../model/generated/scene';
import { replaceGeometry } from './dynamicSegments';
import { type Glyph, glyphDetail, glyphOf, type GlyphToggles } from './glyphs';
import { sigmaSphereMaterial } from './sigmaSphereMaterial';

const PLAIN = new Color(0xe0e6f0);
const POSITIVE = new Color(0xff5a4f);
const NEGATIVE = new Color(0x4f8dff);
const SELECTED = new Color(0xffb020);
const GENERATED = new Color(0x9aa5b8);
const ARROW = 0xe0e6f0;
const UP = new Vector3(0, 1, 0);
/** Dot sizes in CSS pixels: a particle's, and a generated particle's (smaller). */
const DOT_PX = 10;
const GENERATED_DOT_PX = 7;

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
 * Put per-vertex `data` (each attribute's values and components per vertex) into `target`'s
 * geometry: copied into the GPU buffers it has when the sizes match (a drag moves particles, it
 * does not add any), else a new geometry (the old one freed).
 */
function writeAttributes(
  target: Points | LineSegments,
  data: Record<string, readonly [Float32Array, number]>,
): void {
  const geometry = target.geometry;
  const same = Object.entries(data).every(
    ([name, [array]]) =>
      (geometry.getAttribute(name) as BufferAttribute | undefined)?.array.length === array.length,
  );
  if (same) {
    for (const [name, [array]] of Object.entries(data)) {
      const attribute = geometry.getAttribute(name) as BufferAttribute;
      (attribute.array as Float32Array).set(array);
      attribute.needsUpdate = true;
    }
    return;
  }
  replaceGeometry(target, data);
}

/**
 * Round point sprites whose size (CSS pixels) comes per vertex from a `pointSize` attribute:
 * the particles' and the generated particles' dots, two sizes, in one draw call (on SwiftShader
 * each draw costs the GPU process a fixed time, README "Fewer draw calls per frame").
 */
export function dotsMaterial(sprite: DataTexture): PointsMaterial {
  // size 1: three.js sets the size uniform to size x the pixel ratio, the factor per vertex
  const material = new PointsMaterial({
    size: 1,
    sizeAttenuation: false,
    vertexColors: true,
    depthTest: false,
    map: sprite,
    transparent: true,
    alphaTest: 0.3,
  });
  material.onBeforeCompile = (shader) => {
    const sized = shader.vertexShader.replace(
      'gl_PointSize = size;',
      'gl_PointSize = pointSize * size;',
    );
    shader.vertexShader = `attribute float pointSize;\n${sized}`;
  };
  material.customProgramCacheKey = () => 'jetfield-dots';
  return material;
}

/** An InstancedMesh that grows (by replacement under `parent`) when more instances are needed. */
class GrowingInstances {
  mesh: InstancedMesh;

  constructor(
    private readonly parent: Group,
    private readonly geometry: BufferGeometry,
    private readonly material: Material,
    private capacity = 64,
  ) {
    this.mesh = this.make();
  }

  /** Room for `n` instances; sets the drawn count. */
  reserve(n: number): InstancedMesh {
    if (n > this.capacity) {
      this.capacity = Math.max(n, 2 * this.capacity);
      this.parent.remove(this.mesh);
      this.mesh.dispose();
      this.mesh = this.make();
    }
    this.mesh.count = n;
    this.mesh.visible = n > 0;
    return this.mesh;
  }

  dispose(): void {
    this.mesh.dispose();
  }

  private make(): InstancedMesh {
    const mesh = new InstancedMesh(this.geometry, this.material, this.capacity);
    mesh.instanceMatrix.setUsage(DynamicDrawUsage);
    mesh.frustumCulled = false;
    mesh.count = 0;
    this.parent.add(mesh);
    return mesh;
  }
}

/**
 * Particle glyphs: a dot (red / blue by vorticity sign, orange when selected), a faint disc
 * (2D) or sphere (3D: a disc facing the camera, view/sigmaSphereMaterial.ts) of radius sigma,
 * and the momentum / target velocity arrow.
 * Generated particles (from elements, as solved by the server) are drawn smaller and grey.
 * What the scene panel toggles off, and past a few hundred particles the discs and arrows, are
 * drawn only for the selected and hovered particles (view/glyphs.ts glyphDetail).
 * Everything is a handful of objects whose buffers are rewritten on `set` (instanced bodies and
 * arrow heads, one line set for the shafts, one point set), with materials made once, so a
 * redraw while dragging allocates no GPU programs.
 */
export class ParticleLayer {
  readonly object = new Group();
  private readonly disc = new CircleGeometry(1, 48);
  private readonly cone = new ConeGeometry(0.5, 1, 5, 1).translate(0, -0.5, 0);
  private readonly sigmaMaterial = new MeshBasicMaterial({
    color: 0x6f8fbf,
    transparent: true,
    opacity: 0.14,
    depthWrite: false,
  });
  private readonly sphereMaterial = sigmaSphereMaterial(0x6f8fbf);
  private readonly headMaterial = new MeshBasicMaterial({ color: ARROW });
  private readonly shaftMaterial = new LineBasicMaterial({ color: ARROW });
  private readonly sprite = discTexture();
  private readonly dotMaterial = dotsMaterial(this.sprite);
  private readonly discs: GrowingInstances;
  private readonly spheres: GrowingInstances;
  private readonly heads: GrowingInstances;
  private readonly shafts = new LineSegments(new BufferGeometry(), this.shaftMaterial);
  /** Generated particles' dots first, the particles' own after: drawn over them. */
  private readonly dots = new Points(new BufferGeometry(), this.dotMaterial);
  private toggles: GlyphToggles = { dots: true, sigma: true, arrows: true };
  private hovered: number | null = null;
  private inspected: number | null = null;
  private bodiesDrawn = 0;
  private content: {
    particles: readonly Particle[];
    selected: ReadonlySet<number>;
    generated: readonly Particle[];
    dim: 2 | 3;
  } = { particles: [], selected: new Set(), generated: [], dim: 2 };
  /** Glyphs drawn by the last redraw (the viewport publishes them as probes). */
  drawn = { dots: 0, bodies: 0, arrows: 0 };

  constructor() {
    this.object.name = 'particles';
    this.object.renderOrder = 2;
    this.discs = new GrowingInstances(this.object, this.disc, this.sigmaMaterial);
    // 3D: the same unit disc, turned to face the camera by its material
    this.spheres = new GrowingInstances(this.object, this.disc, this.sphereMaterial);
    this.heads = new GrowingInstances(this.object, this.cone, this.headMaterial);
    for (const o of [this.shafts, this.dots]) {
      o.frustumCulled = false;
      this.object.add(o);
    }
    this.dots.renderOrder = 3;
  }

  /** Which glyphs are drawn; redraws the last content. */
  setToggles(toggles: GlyphToggles): void {
    this.toggles = toggles;
    this.redraw();
  }

  /**
   * The particle under the pointer (index into the particles) and the generated particle being
   * inspected (index into the generated ones): drawn in full even where glyphs are thinned.
   */
  setEmphasis(hovered: number | null, generated: number | null): void {
    if (hovered === this.hovered && generated === this.inspected) return;
    this.hovered = hovered;
    this.inspected = generated;
    this.redraw();
  }

  set(
    particles: readonly Particle[],
    selected: ReadonlySet<number>,
    generated: readonly Particle[],
    dim: 2 | 3,
  ): void {
    this.content = { particles, selected, generated, dim };
    this.redraw();
  }

  private redraw(): void {
    const { particles, selected, generated, dim } = this.content;
    const detail = glyphDetail(particles.length + generated.length, this.toggles);
    const own = particles.map((p, i) => ({
      g: glyphOf(p),
      marked: selected.has(i),
      shown: selected.has(i) || i === this.hovered,
    }));
    const gen = generated.map((p, i) => ({
      g: glyphOf(p),
      marked: i === this.inspected,
      shown: i === this.inspected,
    }));
    const spin = (g: Glyph, plain: Color) =>
      g.spin > 0 ? POSITIVE : g.spin < 0 ? NEGATIVE : plain;
    const size = (px: number, shown: boolean) => (shown ? px : px * detail.dotScale);
    const dots = [
      ...gen.map((d) => ({
        ...d,
        color: d.marked ? SELECTED : spin(d.g, GENERATED),
        size: size(GENERATED_DOT_PX, d.shown),
      })),
      ...own.map((d) => ({
        ...d,
        color: d.marked ? SELECTED : spin(d.g, PLAIN),
        size: size(DOT_PX, d.shown),
      })),
    ].filter((d) => detail.dots || d.shown);
    this.setDots(dots.map((d) => ({ position: d.g.position, color: d.color, size: d.size })));
    const bodies = [
      ...own.map((d) => ({ ...d, scale: 1 })),
      ...gen.map((d) => ({ ...d, scale: 0.6 })),
    ];
    this.setBodies(
      bodies.filter((b) => detail.sigma || b.shown).map((b) => b.g),
      dim,
    );
    this.setArrows(bodies.filter((b) => b.g.arrow !== null && (detail.arrows || b.shown)));
    this.drawn = { dots: dots.length, bodies: this.bodiesDrawn, arrows: this.heads.mesh.count };
  }

  private setBodies(glyphs: readonly Glyph[], dim: 2 | 3): void {
    const active = dim === 2 ? this.discs : this.spheres;
    (dim === 2 ? this.spheres : this.discs).reserve(0);
    const mesh = active.reserve(glyphs.length);
    this.bodiesDrawn = glyphs.length;
    const m = new Matrix4();
    glyphs.forEach((g, k) => {
      const [x, y, z] = g.position;
      m.makeScale(g.sigma, g.sigma, g.sigma).setPosition(x, y, dim === 2 ? -0.01 : z);
      mesh.setMatrixAt(k, m);
    });
    mesh.instanceMatrix.needsUpdate = true;
  }

  /**
   * ArrowHelper's layout: shaft to length - head, a cone head of 0.3 length and 0.2 length width;
   * length sigma * scale.
   */
  private setArrows(items: readonly { g: Glyph; scale: number }[]): void {
    const mesh = this.heads.reserve(items.length);
    const line = new Float32Array(items.length * 6);
    const m = new Matrix4();
    const q = new Quaternion();
    const dir = new Vector3();
    const tip = new Vector3();
    items.forEach(({ g, scale }, k) => {
      const length = g.sigma * scale;
      const head = 0.3 * length;
      dir.set(...g.arrow!).normalize();
      const [x, y, z] = g.position;
      tip.set(x, y, z).addScaledVector(dir, length);
      const base = tip.clone().addScaledVector(dir, -head);
      line.set([x, y, z, base.x, base.y, base.z], 6 * k);
      q.setFromUnitVectors(UP, dir);
      mesh.setMatrixAt(k, m.compose(tip, q, new Vector3(0.2 * length, head, 0.2 * length)));
    });
    mesh.instanceMatrix.needsUpdate = true;
    writeAttributes(this.shafts, { position: [line, 3] });
  }

  private setDots(
    dots: readonly { position: readonly [number, number, number]; color: Color; size: number }[],
  ): void {
    writeAttributes(this.dots, {
      position: [new Float32Array(dots.flatMap((d) => d.position)), 3],
      color: [new Float32Array(dots.flatMap((d) => [d.color.r, d.color.g, d.color.b])), 3],
      pointSize: [new Float32Array(dots.map((d) => d.size)), 1],
    });
  }

  dispose(): void {
    for (const i of [this.discs, this.spheres, this.heads]) i.dispose();
    for (const o of [this.shafts, this.dots]) o.geometry.dispose();
    for (const g of [this.disc, this.cone]) g.dispose();
    this.sprite.dispose();
    for (const m of [
      this.sigmaMaterial,
      this.sphereMaterial,
      this.headMaterial,
      this.shaftMaterial,
      this.dotMaterial,
    ])
      m.dispose();
  }
}
