import { ApiError } from './errors';
import type { Polyline, StreamlinesResult } from './types';

function fail(what: string): never {
  throw new ApiError(0, `malformed response from the server: ${what}`);
}

function isFiniteArray(value: unknown): value is number[] {
  return Array.isArray(value) && value.every((x) => typeof x === 'number' && Number.isFinite(x));
}

function checkPolyline(value: unknown, index: number, dim: number | null): Polyline {
  const line = value as Partial<Polyline> | null;
  if (typeof line !== 'object' || line === null) fail(`lines[${index}] is not an object`);
  const { points, speeds } = line;
  if (!Array.isArray(points)) fail(`lines[${index}].points is not an array`);
  if (!isFiniteArray(speeds) || speeds.length !== points.length) {
    fail(`lines[${index}].speeds must be ${points.length} finite numbers`);
  }
  points.forEach((p, k) => {
    if (!isFiniteArray(p) || (dim !== null && p.length !== dim)) {
      fail(`lines[${index}].points[${k}] must be ${dim ?? 'd'} finite numbers`);
    }
  });
  return { points, speeds };
}

/** Check the shape of a streamlines answer; `dim` fixes the point length when given. */
export function parseStreamlines(body: unknown, dim: number | null = null): StreamlinesResult {
  const b = body as Partial<StreamlinesResult> | null;
  if (typeof b !== 'object' || b === null) fail('body is not an object');
  if (!Array.isArray(b.lines)) fail('lines is not an array');
  if (!Array.isArray(b.warnings) || !b.warnings.every((w) => typeof w === 'string'))
    fail('warnings is not a list of strings');
  const lines = b.lines.map((line, i) => checkPolyline(line, i, dim));
  const solve =
    b.solve === undefined || b.solve === null ? null : (b.solve as Record<string, unknown>);
  return { lines, warnings: b.warnings, solve };
}
