import {
  BufferAttribute,
  BufferGeometry,
  DataTexture,
  Group,
  LinearFilter,
  Mesh,
  MeshBasicMaterial,
  PlaneGeometry,
  Points,
  PointsMaterial,
  RGBAFormat,
  UnsignedByteType,
} from 'three';

/**
 * A density on a cell-centred grid over a box, x fastest: density[(k * ny + j) * nx + i] (nz 1
 * or absent in 2D).
 */
export interface DensityImage {
  readonly nx: number;
  readonly ny: number;
  readonly nz?: number;
  readonly density: Float32Array;
  readonly min: readonly number[];
  readonly max: readonly number[];
}

export interface DensityLayerOptions {
  readonly name: string;
  /** sRGB bytes of the density's colour. */
  readonly rgb: readonly [number, number, number];
  /** Drawn before the other layers (more negative: further under). */
  readonly renderOrder: number;
  /** z of the 2D plane (under the lines at z = 0). */
  readonly planeZ: number;
  /** Opacity of one 3D point of saturated density (many overlap along a view ray). */
  readonly pointOpacity?: number;
}

/**
 * A density drawn with opacity 1 - exp(-d / scale) (thin is faint, thick saturates instead of
 * clipping): in 2D one textured plane over the box under the lines (it writes no depth); in 3D
 * one point per cell, its alpha from the density, blended without depth writes.
 */
export class DensityLayer {
  readonly object = new Group();
  private readonly plane: Mesh;
  private readonly planeMaterial = new MeshBasicMaterial({
    transparent: true,
    depthWrite: false,
    toneMapped: false,
  });
  private texture: DataTexture | null = null;
  private pixels = new Uint8Array(0);
  private readonly points: Points;
  private readonly pointMaterial: PointsMaterial;
  private pointKey = '';
  private positions = new Float32Array(0);
  private colours = new Float32Array(0);
  private drawnPoints = 0;
  private shown = false;

  constructor(private readonly options: DensityLayerOptions) {
    this.object.name = options.name;
    this.plane = new Mesh(new PlaneGeometry(1, 1), this.planeMaterial);
    this.plane.renderOrder = options.renderOrder;
    this.pointMaterial = new PointsMaterial({
      vertexColors: true,
      transparent: true,
      depthWrite: false,
      toneMapped: false,
      sizeAttenuation: true,
    });
    this.points = new Points(new BufferGeometry(), this.pointMaterial);
    this.points.renderOrder = options.renderOrder;
    this.points.frustumCulled = false;
    this.object.add(this.plane, this.points);
    this.plane.visible = false;
    this.points.visible = false;
  }

  get visible(): boolean {
    return this.shown;
  }

  /** Draw `image` (opacity 1 - exp(-d / scale)); null hides it. */
  set(image: DensityImage | null, scale = 1): void {
    this.shown = image !== null;
    this.plane.visible = false;
    this.points.visible = false;
    if (!image) return;
    if ((image.nz ?? 1) > 1 || image.min.length === 3) this.setPoints(image, scale);
    else this.setPlane(image, scale);
  }

  /** Opacity byte of 2D texel (i, j) as drawn (test probe). */
  alphaAt(i: number, j: number): number {
    const nx = this.texture?.image.width ?? 0;
    return this.pixels[4 * (j * nx + i) + 3] ?? 0;
  }

  dispose(): void {
    this.plane.geometry.dispose();
    this.texture?.dispose();
    this.planeMaterial.dispose();
    this.points.geometry.dispose();
    this.pointMaterial.dispose();
  }

  private setPlane(image: DensityImage, scale: number): void {
    const { nx, ny, density, min, max } = image;
    if (!this.texture || this.texture.image.width !== nx || this.texture.image.height !== ny) {
      this.texture?.dispose();
      this.pixels = new Uint8Array(4 * nx * ny);
      for (let c = 0; c < nx * ny; c++) this.pixels.set(this.options.rgb, 4 * c);
      const texture = new DataTexture(this.pixels, nx, ny, RGBAFormat, UnsignedByteType);
      texture.magFilter = LinearFilter;
      texture.minFilter = LinearFilter;
      this.texture = texture;
      this.planeMaterial.map = texture;
      this.planeMaterial.needsUpdate = true;
    }
    const inv = 1 / scale;
    const pixels = this.pixels;
    for (let c = 0; c < nx * ny; c++) {
      const d = density[c];
      pixels[4 * c + 3] = d > 0 ? Math.round(255 * (1 - Math.exp(-d * inv))) : 0;
    }
    this.texture.needsUpdate = true;
    this.plane.scale.set(max[0] - min[0], max[1] - min[1], 1);
    this.plane.position.set((min[0] + max[0]) / 2, (min[1] + max[1]) / 2, this.options.planeZ);
    this.plane.visible = true;
  }

  /** Only cells with visible density become points (a puff fills a small part of the box). */
  private setPoints(image: DensityImage, scale: number): void {
    const { nx, ny, density, min, max } = image;
    const nz = image.nz ?? 1;
    const key = `${nx},${ny},${nz},${min},${max}`;
    const h = [0, 1, 2].map((a) => ((max[a] ?? 0) - (min[a] ?? 0)) / [nx, ny, nz][a]);
    if (key !== this.pointKey) {
      this.pointKey = key;
      const count = nx * ny * nz;
      this.positions = new Float32Array(3 * count);
      this.colours = new Float32Array(4 * count);
      const geometry = new BufferGeometry();
      geometry.setAttribute('position', new BufferAttribute(this.positions, 3));
      geometry.setAttribute('color', new BufferAttribute(this.colours, 4));
      this.points.geometry.dispose();
      this.points.geometry = geometry;
      this.pointMaterial.size = 2 * Math.max(...h);
    }
    const [r, g, b] = this.options.rgb.map((v) => (v / 255) ** 2.2);
    const inv = 1 / scale;
    const peak = this.options.pointOpacity ?? 0.35;
    const { positions, colours } = this;
    const z0 = min[2] ?? 0;
    let n = 0;
    let c = 0;
    for (let k = 0; k < nz; k++)
      for (let j = 0; j < ny; j++)
        for (let i = 0; i < nx; i++, c++) {
          const d = density[c];
          if (!(d > 0)) continue;
          const alpha = peak * (1 - Math.exp(-d * inv));
          if (alpha < 1 / 255) continue;
          positions[3 * n] = min[0] + (i + 0.5) * h[0];
          positions[3 * n + 1] = min[1] + (j + 0.5) * h[1];
          positions[3 * n + 2] = z0 + (k + 0.5) * h[2];
          colours[4 * n] = r;
          colours[4 * n + 1] = g;
          colours[4 * n + 2] = b;
          colours[4 * n + 3] = alpha;
          n++;
        }
    const geometry = this.points.geometry;
    geometry.setDrawRange(0, n);
    const position = geometry.getAttribute('position') as BufferAttribute;
    const colour = geometry.getAttribute('color') as BufferAttribute;
    position.clearUpdateRanges();
    position.addUpdateRange(0, 3 * n);
    position.needsUpdate = true;
    colour.clearUpdateRanges();
    colour.addUpdateRange(0, 4 * n);
    colour.needsUpdate = true;
    this.drawnPoints = n;
    this.points.visible = true;
  }

  /** Points drawn in 3D (cells with visible density). */
  get pointCount(): number {
    return this.points.visible ? this.drawnPoints : 0;
  }
}
