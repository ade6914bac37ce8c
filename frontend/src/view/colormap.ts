/**
 * Speed colouring: a perceptually ordered ramp from blue through teal to yellow (viridis's upper
 * part).
 */
import { Color, SRGBColorSpace } from 'three';

export type RGB = [number, number, number];

/** The 3D and 2D views' background (sRGB), the colour every glyph and line is seen against. */
export const VIEW_BACKGROUND = 0x10141c;

/**
 * Control points of the ramp, t = 0 .. 1 evenly spaced (sRGB: what the legend's CSS gradient
 * draws): viridis from 0.3 to 1 in steps of 0.1. Its lower part is too dark for the view's
 * background: the slowest lines, rgb(68 1 84) at 0, stood at a contrast of 1.2:1 and all but
 * vanished; from 0.3 they stand at 2.8:1 and the ramp's lightness still rises throughout.
 */
export const SPEED_RAMP: readonly RGB[] = [
  [0.207, 0.372, 0.553],
  [0.164, 0.471, 0.558],
  [0.128, 0.567, 0.551],
  [0.135, 0.659, 0.518],
  [0.267, 0.749, 0.441],
  [0.478, 0.821, 0.318],
  [0.741, 0.873, 0.15],
  [0.993, 0.906, 0.144],
];

/** Colour of `t` in [0, 1] (clamped; NaN maps to the low end). */
export function rampColor(t: number): RGB {
  const x = Number.isNaN(t) ? 0 : Math.min(1, Math.max(0, t));
  const scaled = x * (SPEED_RAMP.length - 1);
  const i = Math.min(SPEED_RAMP.length - 2, Math.floor(scaled));
  const f = scaled - i;
  const a = SPEED_RAMP[i];
  const b = SPEED_RAMP[i + 1];
  return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])];
}

/**
 * The ramp as WebGL vertex and instance colours. three.js takes those as linear RGB and encodes its
 * output to sRGB, so a ramp value written as is drew lighter than the legend shows it (viridis's
 * darkest colour rgb(68 1 84), the legend's low end then, came out near rgb(141 16 155)). Converted
 * with three.js's own sRGB decoding, once per entry of a table (a conversion per vertex would be
 * three powers each, for the 66 000 vertices of a tornado's full set).
 */
export const VERTEX_RAMP_SIZE = 1024;
const VERTEX_RAMP = (() => {
  const table = new Float32Array(3 * VERTEX_RAMP_SIZE);
  for (let k = 0; k < VERTEX_RAMP_SIZE; k++)
    table.set(vertexColorOf(rampColor(k / (VERTEX_RAMP_SIZE - 1))), 3 * k);
  return table;
})();

/**
 * An sRGB colour (as the page shows it) as the linear RGB a WebGL vertex or instance colour takes.
 */
export function vertexColorOf(srgb: readonly [number, number, number]): RGB {
  const c = new Color().setRGB(srgb[0], srgb[1], srgb[2], SRGBColorSpace);
  return [c.r, c.g, c.b];
}

/** Write the vertex colour of `t` (clamped; NaN maps to the low end) at `out[at .. at + 2]`. */
export function writeVertexRampColor(t: number, out: Float32Array, at: number): void {
  const x = Number.isNaN(t) ? 0 : Math.min(1, Math.max(0, t));
  const k = 3 * Math.round(x * (VERTEX_RAMP_SIZE - 1));
  out[at] = VERTEX_RAMP[k];
  out[at + 1] = VERTEX_RAMP[k + 1];
  out[at + 2] = VERTEX_RAMP[k + 2];
}
