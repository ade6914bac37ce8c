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
  NearestFilter,
  PlaneGeometry,
  RGBAFormat,
  ShaderMaterial,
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

/**
 * The texels are the ramp's sRGB bytes, written to the view as they are: no sRGB decode per
 * texel fetch and no encode per fragment (a software rasteriser pays for both on every pixel of
 * a slice that fills the view, on every frame of a drag).
 */
const vertexShader = /* glsl */ `
varying vec2 vUv;
void main() {
  vUv = uv;
  gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}
`;
const fragmentShader = /* glsl */ `
uniform sampler2D map;
uniform float alpha;
varying vec2 vUv;
void main() {
  gl_FragColor = vec4(texture2D(map, vUv).rgb, alpha);
}
`;

export class SliceLayer {
  readonly object: Mesh;
  private readonly material = new ShaderMaterial({
    vertexShader,
    fragmentShader,
    uniforms: { map: { value: null }, alpha: { value: OPACITY_3D } },
    transparent: true,
    opacity: OPACITY_3D,
    depthWrite: false,
    side: DoubleSide,
  });
  private texture: DataTexture | null = null;
  private pixels = new Uint8Array(0);
  private nearest = false;

  constructor() {
    this.object = new Mesh(new PlaneGeometry(1, 1), this.material);
    this.object.name = 'scalar slice';
    this.object.renderOrder = -2;
    this.object.visible = false;
  }

  get visible(): boolean {
    return this.object.visible;
  }

  /**
   * Texels drawn as cells (nearest) or blended (linear, the default). On a software rasteriser a
   * gesture's frames are drawn smaller and up-scaled, where the blend hardly shows but costs four
   * fetches a pixel.
   */
  setNearest(on: boolean): void {
    if (on === this.nearest) return;
    this.nearest = on;
    if (this.texture) this.applyFilter(this.texture);
  }

  /** Whether texels are drawn as cells now (a probe for the tests). */
  get filter(): 'nearest' | 'linear' {
    return this.nearest ? 'nearest' : 'linear';
  }

  private applyFilter(texture: DataTexture): void {
    const filter = this.nearest ? NearestFilter : LinearFilter;
    texture.magFilter = filter;
    texture.minFilter = filter;
    texture.needsUpdate = true;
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
      this.applyFilter(texture);
      this.texture = texture;
      this.material.uniforms.map.value = texture;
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
      // in 2D it is drawn first and behind everything: a depth test there is a read per pixel
      // that a software rasteriser pays for on every frame, for nothing
      this.material.depthTest = !flat;
      this.material.opacity = flat ? 1 : OPACITY_3D;
      this.material.uniforms.alpha.value = this.material.opacity;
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
