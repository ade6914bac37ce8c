/**
 * The scalar slice (model/scalarSlice.ts) as one textured plane on the drawing plane, under the
 * streamlines: in 2D just behind them, opaque (its colours mixed with the background already: no
 * blending over the whole view, which a software rasteriser pays for on every frame); in 3D at
 * z = planeZ across the box, translucent (it writes no depth, so the lines in front of it and
 * behind it both show, those behind through it).
 */
import {
  DataTexture,
  DoubleSide,
  LinearFilter,
  Mesh,
  MeshBasicMaterial,
  PlaneGeometry,
  RGBAFormat,
  SRGBColorSpace,
  UnsignedByteType,
} from 'three';
import { unitOf } from '../model/flowScalars';
import type { SliceGrid } from '../model/scalarSlice';
import { type RampName, VIEW_BACKGROUND, writeByteRampColor } from './colormap';

/** How much of the ramp's colour the slice shows: over the 2D background, and in 3D. */
const OPACITY = 0.85;
/** In 3D the plane is see-through enough that the lines behind it still read. */
const OPACITY_3D = 0.55;
const BACKGROUND = [16, 8, 0].map((shift) => (VIEW_BACKGROUND >> shift) & 255);

export interface SliceImage {
  readonly grid: SliceGrid;
  readonly values: Float32Array;
  readonly range: readonly [number, number];
  readonly ramp: RampName;
}

export class SliceLayer {
  readonly object: Mesh;
  private readonly material = new MeshBasicMaterial({
    transparent: true,
    opacity: OPACITY_3D,
    depthWrite: false,
    side: DoubleSide,
    toneMapped: false,
  });
  private texture: DataTexture | null = null;
  private pixels = new Uint8Array(0);

  constructor() {
    this.object = new Mesh(new PlaneGeometry(1, 1), this.material);
    this.object.name = 'scalar slice';
    this.object.renderOrder = -2;
    this.object.visible = false;
  }

  get visible(): boolean {
    return this.object.visible;
  }

  /** Draw `image` on the plane, in 2D (`dim` 2) just behind z = 0; null hides it. */
  set(image: SliceImage | null, dim: 2 | 3): void {
    if (!image) {
      this.object.visible = false;
      return;
    }
    const { grid, values, range, ramp } = image;
    const { nx, ny, min, max } = grid;
    if (!this.texture || this.texture.image.width !== nx || this.texture.image.height !== ny) {
      this.texture?.dispose();
      this.pixels = new Uint8Array(4 * nx * ny).fill(255);
      const texture = new DataTexture(this.pixels, nx, ny, RGBAFormat, UnsignedByteType);
      texture.colorSpace = SRGBColorSpace;
      texture.magFilter = LinearFilter;
      texture.minFilter = LinearFilter;
      this.texture = texture;
      this.material.map = texture;
      this.material.needsUpdate = true;
    }
    const pixels = this.pixels;
    const flat = dim === 2;
    for (let c = 0; c < nx * ny; c++) {
      writeByteRampColor(unitOf(values[c], range), pixels, 4 * c, ramp);
      if (!flat) continue;
      for (let k = 0; k < 3; k++)
        pixels[4 * c + k] = Math.round(OPACITY * pixels[4 * c + k] + (1 - OPACITY) * BACKGROUND[k]);
    }
    if (this.material.transparent !== !flat) {
      this.material.transparent = !flat;
      this.material.opacity = flat ? 1 : OPACITY_3D;
      this.material.needsUpdate = true;
    }
    this.texture.needsUpdate = true;
    this.object.scale.set(max[0] - min[0], max[1] - min[1], 1);
    const z = dim === 2 ? -0.02 : grid.z;
    this.object.position.set((min[0] + max[0]) / 2, (min[1] + max[1]) / 2, z);
    this.object.visible = true;
  }

  /** The sRGB bytes of texel (i, j) as drawn (test probe). */
  texel(i: number, j: number): number[] {
    const nx = this.texture?.image.width ?? 0;
    return Array.from(this.pixels.subarray(4 * (j * nx + i), 4 * (j * nx + i) + 3));
  }

  dispose(): void {
    this.object.geometry.dispose();
    this.texture?.dispose();
    this.material.dispose();
  }
}
