/** Speed colouring: a perceptually ordered ramp from dark blue through teal to yellow. */

export type RGB = [number, number, number];

/** Control points of the ramp, t = 0 .. 1 evenly spaced (viridis-like, in linear-ish RGB). */
export const SPEED_RAMP: readonly RGB[] = [
  [0.267, 0.005, 0.329],
  [0.229, 0.322, 0.546],
  [0.128, 0.567, 0.551],
  [0.369, 0.789, 0.383],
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
