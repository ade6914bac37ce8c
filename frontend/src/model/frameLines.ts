/**
 * Streamlines of one frame of a moving field, traced in the browser (model/jetField.ts) so that a
 * played or scrubbed motion redraws its lines at once, without a round trip per frame: seeds on a
 * regular grid over the box, RK4 both ways at a fixed fraction of the box per step, stopped at
 * the box or where the flow stalls. Coarser than the server's evenly spaced lines, on purpose.
 */
import type { FieldParticle } from './jetField';
import { JetField } from './jetField';

export interface FrameLine {
  points: number[][];
  speeds: number[];
}

export interface FrameLineOptions {
  /** Seeds along the longer side of the box (fewer along the others). */
  readonly seedsAlong?: number;
  /** Steps each way from a seed. */
  readonly steps?: number;
}

type Box = { readonly min: readonly number[]; readonly max: readonly number[] };

function seeds(box: Box, dim: number, along: number): number[][] {
  const size = box.max.map((x, i) => x - box.min[i]);
  const longest = Math.max(...size.slice(0, dim));
  const counts = size.slice(0, dim).map((s) => Math.max(1, Math.round((along * s) / longest)));
  if (dim === 3) counts[2] = Math.max(1, Math.round(counts[2] / 2));
  const out: number[][] = [];
  const at = (i: number, k: number) => box.min[i] + ((k + 0.5) * size[i]) / counts[i];
  for (let a = 0; a < counts[0]; a++)
    for (let b = 0; b < counts[1]; b++)
      if (dim === 2) out.push([at(0, a), at(1, b)]);
      else for (let c = 0; c < counts[2]; c++) out.push([at(0, a), at(1, b), at(2, c)]);
  return out;
}

const inside = (p: readonly number[], box: Box) =>
  p.every((x, i) => x >= box.min[i] && x <= box.max[i]);

function half(field: JetField, seed: number[], box: Box, h: number, steps: number): number[][] {
  const d = seed.length;
  const out: number[][] = [];
  let x = seed;
  const v = new Float64Array(d);
  const at = (p: readonly number[]) => Array.from(field.velocityAt(p, v));
  for (let s = 0; s < steps; s++) {
    const k1 = at(x);
    const speed = Math.hypot(...k1);
    if (!(speed > 1e-12)) break;
    const move = (p: number[], k: number[], f: number) =>
      p.map((c, i) => c + (f * h * k[i]) / speed);
    const k2 = at(move(x, k1, 0.5));
    const k3 = at(move(x, k2, 0.5));
    const k4 = at(move(x, k3, 1));
    const next = x.map((c, i) => c + (h * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])) / (6 * speed));
    if (!next.every(Number.isFinite) || !inside(next, box)) break;
    out.push(next);
    x = next;
  }
  return out;
}

/** The lines of the field of `particles` in `box` (each point with the speed there). */
export function frameLines(
  particles: readonly FieldParticle[],
  dim: 2 | 3,
  a: number,
  box: Box,
  options: FrameLineOptions = {},
): FrameLine[] {
  if (particles.length === 0) return [];
  const field = new JetField(particles, { dim, a });
  const along = options.seedsAlong ?? (dim === 2 ? 10 : 5);
  const steps = options.steps ?? 40;
  const size = Math.max(...box.max.map((x, i) => x - box.min[i]).slice(0, dim));
  const h = size / (2.5 * along * 8);
  const v = new Float64Array(dim);
  const speedAt = (p: readonly number[]) => Math.hypot(...field.velocityAt(p, v));
  const lines: FrameLine[] = [];
  for (const seed of seeds(box, dim, along)) {
    const forward = half(field, seed, box, h, steps);
    const backward = half(field, seed, box, -h, steps).reverse();
    const points = [...backward, seed, ...forward];
    if (points.length < 2) continue;
    lines.push({ points, speeds: points.map(speedAt) });
  }
  return lines;
}
