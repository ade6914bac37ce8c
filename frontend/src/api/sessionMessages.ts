/** JSON messages of the live session (shared/schema/session.schema.json). */
import type { JetfieldScene } from '../model/generated/scene';
import { ApiError } from './errors';

export interface SessionSettings {
  maxLines?: number;
  density?: number;
  seed?: number;
  maxSteps?: number;
  coarseLines?: number;
}

export interface SceneMessage {
  type: 'scene';
  revision: number;
  scene: JetfieldScene;
  settings?: SessionSettings;
  /** A step of a gesture in progress: the server holds its full pass back for the next step. */
  interactive?: boolean;
}

export interface SolveReport {
  particles: number;
  constrained: number;
  free: number;
  warnings: string[];
  [key: string]: unknown;
}

export interface SolveMessage {
  type: 'solve';
  revision: number;
  particles: unknown[];
  report: SolveReport;
}

export interface DoneMessage {
  type: 'done';
  revision: number;
  lines: number;
  coarseLines: number;
  batches: number;
  elapsedMs: number;
  dropped: number;
}

export interface ErrorMessage {
  type: 'error';
  /** null when the server could not read the message's revision. */
  revision: number | null;
  path: string;
  message: string;
}

export type ServerMessage = SolveMessage | DoneMessage | ErrorMessage;

function fail(what: string): never {
  throw new ApiError(0, `malformed message from the server: ${what}`);
}

const isCount = (v: unknown): v is number => Number.isInteger(v) && (v as number) >= 0;

/** Parse and shape-check one JSON text message from the server. */
export function parseServerMessage(text: string): ServerMessage {
  let body: unknown;
  try {
    body = JSON.parse(text);
  } catch {
    fail('not JSON');
  }
  if (typeof body !== 'object' || body === null || Array.isArray(body)) fail('not an object');
  const m = body as Record<string, unknown>;
  if (m.type === 'error') {
    if (m.revision !== null && !isCount(m.revision)) fail('error.revision');
    if (typeof m.path !== 'string' || typeof m.message !== 'string')
      fail('error.path or error.message');
    return m as unknown as ErrorMessage;
  }
  if (!isCount(m.revision)) fail(`${String(m.type)}.revision`);
  if (m.type === 'solve') {
    const report = m.report as Partial<SolveReport> | null;
    if (!Array.isArray(m.particles)) fail('solve.particles');
    if (typeof report !== 'object' || report === null || !Array.isArray(report.warnings))
      fail('solve.report');
    return m as unknown as SolveMessage;
  }
  if (m.type === 'done') {
    for (const key of ['lines', 'coarseLines', 'batches', 'dropped'])
      if (!isCount(m[key])) fail(`done.${key}`);
    if (typeof m.elapsedMs !== 'number') fail('done.elapsedMs');
    return m as unknown as DoneMessage;
  }
  return fail(`unknown type ${JSON.stringify(m.type)}`);
}
