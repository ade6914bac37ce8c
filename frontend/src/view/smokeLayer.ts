import { type DensityImage, DensityLayer } from './densityLayer';

/** What the layer draws: the smoke preview's density grid (model/smoke.ts, model/smoke3d.ts). */
export type SmokeImage = DensityImage;

/** Grey-white smoke (sRGB bytes). */
const SMOKE_RGB = [226, 230, 236] as const;

/**
 * The smoke preview: in 2D a textured plane over the box just under the streamlines, in 3D a
 * point per cell (view/densityLayer.ts).
 */
export class SmokeLayer extends DensityLayer {
  constructor() {
    super({ name: 'smoke', rgb: SMOKE_RGB, renderOrder: -1, planeZ: -0.01 });
  }
}
