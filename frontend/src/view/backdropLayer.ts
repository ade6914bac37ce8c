import { DensityLayer } from './densityLayer';

/** Warm amber, apart from the smoke preview's grey (sRGB bytes). */
const BACKDROP_RGB = [255, 176, 96] as const;

/**
 * A loaded simulation frame's density (app/frameBackdrop.ts): in 2D an image under the smoke and
 * the lines, in 3D a point per cell of its (coarsened) grid (view/densityLayer.ts).
 */
export class BackdropLayer extends DensityLayer {
  constructor() {
    super({ name: 'backdrop', rgb: BACKDROP_RGB, renderOrder: -2, planeZ: -0.02 });
  }
}
