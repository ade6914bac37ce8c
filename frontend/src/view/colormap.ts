/**
 * The view's colour ramps: speed and other unsigned scalars on a perceptually ordered ramp from
 * blue through teal to yellow (viridis's upper part); signed ones (2D vorticity, divergence, a
 * velocity component) on a diverging ramp, blue below zero, light grey at zero, red above.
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

/**
 * Moreland's cool-warm diverging ramp (sRGB), t = 0 .. 1 in steps of 1/8: its centre is a light
 * grey, so lines of zero vorticity stay visible on the dark background, and both ends stand at a
 * contrast above 3:1 against it.
 */
export const DIVERGING_RAMP: readonly RGB[] = [
  [0.23, 0.299, 0.754],
  [0.348, 0.464, 0.889],
  [0.483, 0.623, 0.974],
  [0.668, 0.779, 0.993],
  [0.865, 0.865, 0.865],
  [0.958, 0.759, 0.666],
  [0.958, 0.603, 0.483],
  [0.867, 0.409, 0.322],
  [0.706, 0.016, 0.15],
];

/**
 * A diverging ramp for images under the lines (the scalar slice): dark near zero, as the view's
 * background, and lighter toward both ends (blue below zero, orange-red above), so the lines of
 * the light-centred ramp stay readable over it and the image's extremes stand out.
 */
export const DARK_DIVERGING_RAMP: readonly RGB[] = [
  [0.45, 0.66, 1.0],
  [0.26, 0.43, 0.87],
  [0.14, 0.22, 0.47],
  [0.07, 0.09, 0.14],
  [0.45, 0.12, 0.12],
  [0.8, 0.27, 0.2],
  [1.0, 0.6, 0.38],
];

export type RampName = 'speed' | 'diverging' | 'dark diverging';

export const RAMPS: Readonly<Record<RampName, readonly RGB[]>> = {
  speed: SPEED_RAMP,
  diverging: DIVERGING_RAMP,
  'dark diverging': DARK_DIVERGING_RAMP,
};

/** Colour of `t` in [0, 1] on a ramp (clamped; NaN maps to the low end). */
export function rampColor(t: number, ramp: RampName = 'speed'): RGB {
  const stops = RAMPS[ramp];
  const x = Number.isNaN(t) ? 0 : Math.min(1, Math.max(0, t));
  const scaled = x * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(scaled));
  const f = scaled - i;
  const a = stops[i];
  const b = stops[i + 1];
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
const vertexTable = (ramp: RampName): Float32Array => {
  const table = new Float32Array(3 * VERTEX_RAMP_SIZE);
  for (let k = 0; k < VERTEX_RAMP_SIZE; k++)
    table.set(vertexColorOf(rampColor(k / (VERTEX_RAMP_SIZE - 1), ramp)), 3 * k);
  return table;
};
const VERTEX_RAMPS: Readonly<Record<RampName, Float32Array>> = {
  speed: vertexTable('speed'),
  diverging: vertexTable('diverging'),
  'dark diverging': vertexTable('dark diverging'),
};

/**
 * An sRGB colour (as the page shows it) as the linear RGB a WebGL vertex or instance colour takes.
 */
export function vertexColorOf(srgb: readonly [number, number, number]): RGB {
  const c = new Color().setRGB(srgb[0], srgb[1], srgb[2], SRGBColorSpace);
  return [c.r, c.g, c.b];
}

/**
 * Write the vertex colour of `t` on `ramp` (clamped; NaN maps to the low end) at
 * `out[at .. at + 2]`.
 */
export function writeVertexRampColor(
  t: number,
  out: Float32Array,
  at: number,
  ramp: RampName = 'speed',
): void {
  const table = VERTEX_RAMPS[ramp];
  const x = Number.isNaN(t) ? 0 : Math.min(1, Math.max(0, t));
  const k = 3 * Math.round(x * (VERTEX_RAMP_SIZE - 1));
  out[at] = table[k];
  out[at + 1] = table[k + 1];
  out[at + 2] = table[k + 2];
}

/** Write the sRGB bytes of `t` on `ramp` at `out[at .. at + 2]` (a texture's texels). */
export function writeByteRampColor(
  t: number,
  out: Uint8Array,
  at: number,
  ramp: RampName = 'speed',
): void {
  const [r, g, b] = rampColor(t, ramp);
  out[at] = Math.round(255 * r);
  out[at + 1] = Math.round(255 * g);
  out[at + 2] = Math.round(255 * b);
}
