import {
  DataTexture,
  LinearFilter,
  Mesh,
  MeshBasicMaterial,
  PlaneGeometry,
  RGBAFormat,
  UnsignedByteType,
} from 'three';

/** What the layer draws: a (ny, nx) row-major density over a 2D box (model/smoke.ts). */
export interface SmokeImage {
  readonly nx: number;
  readonly ny: number;
  readonly density: Float32Array;
  readonly min: readonly number[];
  readonly max: readonly number[];
}

/** Grey-white smoke (sRGB bytes). */
const SMOKE_RGB = [226, 230, 236] as const;

/**
 * The 2D smoke preview as one textured plane over the box, just under the streamlines (behind
 * them in depth, and it writes no depth). Opacity per texel is 1 - exp(-density / scale), so thin
 * smoke is faint and thick smoke saturates instead of clipping.
 */
export class SmokeLayer {
  readonly object: Mesh;
  private readonly material = new MeshBasicMaterial({
    transparent: true,
    depthWrite: false,
    toneMapped: false,
  });
  private texture: DataTexture | null = null;
  private pixels = new Uint8Array(0);

  constructor() {
    this.object = new Mesh(new PlaneGeometry(1, 1), this.material);
    this.object.name = 'smoke';
    this.object.renderOrder = -1;
    this.object.visible = false;
  }

  get visible(): boolean {
    return this.object.visible;
  }

  /** Draw `image` (opacity 1 - exp(-d / scale)); null hides the plane. */
  set(image: SmokeImage | null, scale = 1): void {
    if (!image) {
      this.object.visible = false;
      return;
    }
    const { nx, ny, density, min, max } = image;
    if (!this.texture || this.texture.image.width !== nx || this.texture.image.height !== ny) {
      this.texture?.dispose();
      this.pixels = new Uint8Array(4 * nx * ny);
      for (let c = 0; c < nx * ny; c++) this.pixels.set(SMOKE_RGB, 4 * c);
      const texture = new DataTexture(this.pixels, nx, ny, RGBAFormat, UnsignedByteType);
      texture.magFilter = LinearFilter;
      texture.minFilter = LinearFilter;
      this.texture = texture;
      this.material.map = texture;
      this.material.needsUpdate = true;
    }
    const inv = 1 / scale;
    const pixels = this.pixels;
    for (let c = 0; c < nx * ny; c++) {
      const d = density[c];
      pixels[4 * c + 3] = d > 0 ? Math.round(255 * (1 - Math.exp(-d * inv))) : 0;
    }
    this.texture.needsUpdate = true;
    this.object.scale.set(max[0] - min[0], max[1] - min[1], 1);
    this.object.position.set((min[0] + max[0]) / 2, (min[1] + max[1]) / 2, -0.01);
    this.object.visible = true;
  }

  /** Opacity byte of texel (i, j) as drawn (test probe). */
  alphaAt(i: number, j: number): number {
    const nx = this.texture?.image.width ?? 0;
    return this.pixels[4 * (j * nx + i) + 3] ?? 0;
  }

  dispose(): void {
    this.object.geometry.dispose();
    this.texture?.dispose();
    this.material.dispose();
  }
}
