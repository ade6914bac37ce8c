/**
 * Typed client of the field export API: `GET /api/exports/formats`, `POST /api/exports` (a file at
 * once for small grids, a background job for big ones) and `/api/jobs/{id}` (status, cancel, file).
 */
import { ApiError } from './errors';
import type { JetfieldScene } from '../model/generated/scene';
import {
  type ClientOptions,
  expectShape,
  type FetchLike,
  jsonInit,
  readJson,
  resolveOptions,
  send,
} from './http';

export type FormatId = 'npz' | 'fga' | 'vf' | 'vdb' | 'vti' | 'csv' | 'json' | 'obj' | 'ply';
export type PresetId = 'identity' | 'unreal' | 'unity' | 'houdini' | 'blender';
export type JobStatus = 'queued' | 'running' | 'done' | 'failed' | 'cancelled';

export interface ExportFormat {
  readonly id: FormatId;
  readonly extension: string;
  readonly label: string;
  readonly kind: 'grid' | 'particles' | 'lines';
  readonly needs3D: boolean;
  /** Most samples per axis the host accepts (FGA: 128), or null. */
  readonly maxSize: number | null;
  readonly mediaType: string;
  readonly available: boolean;
  /** Why it is unavailable (or, when available, what provides it). */
  readonly reason: string;
  readonly notes: string;
}

export interface AxisPreset {
  readonly id: PresetId;
  readonly description: string;
  readonly upAxis: string;
  readonly handedness: string;
  readonly units: string;
  readonly gridName: string;
  readonly lengthScale: number;
  /** Host x, y, z as signed axes of ours, e.g. ["x", "z", "y"]. */
  readonly axisMap: readonly string[];
}

export interface ExportFormats {
  readonly formats: readonly ExportFormat[];
  readonly presets: readonly AxisPreset[];
  readonly vdb: { readonly available: boolean; readonly reason: string };
  /** Grids with more voxels run as background jobs. */
  readonly jobThresholdVoxels: number;
  readonly maxVoxels: number;
  readonly maxResolution: number;
}

export interface ExportRequest {
  scene: JetfieldScene;
  format: FormatId;
  /** Samples per axis (grid formats), one entry per scene dimension. */
  resolution?: number[];
  /** Box to sample; default the scene's bounds. */
  bounds?: { min: number[]; max: number[] };
  preset?: PresetId;
  normalize?: boolean;
  vtiArrays?: ('speed' | 'vorticity' | 'divergence')[];
}

/** The export report (grid formats have the divergence fields; particle lists the count). */
export interface ExportReport {
  readonly format: string;
  readonly resolution?: readonly number[];
  readonly preset?: string;
  readonly boundsMin?: readonly number[];
  readonly boundsMax?: readonly number[];
  readonly normalized?: boolean;
  readonly normalizationScale?: number;
  readonly maxSpeed?: number;
  /** max |div u| by finite differences on the exported grid. */
  readonly fdMaxAbsDiv?: number;
  readonly fdMeanAbsDiv?: number;
  readonly fdRelativeDiv?: number;
  /** max |div u| of the analytic field at probe points (~0). */
  readonly analyticMaxAbsDiv?: number;
  readonly particles?: number;
  readonly bytes?: number;
  readonly warnings?: readonly string[];
  readonly notes?: readonly string[];
  readonly [key: string]: unknown;
}

export interface Job {
  readonly id: string;
  readonly kind: string;
  readonly status: JobStatus;
  /** In [0, 1]. */
  readonly progress: number;
  readonly etaSeconds: number | null;
  readonly elapsedSeconds: number;
  readonly report: ExportReport | null;
  readonly error: string | null;
  readonly filename: string | null;
  readonly cancelRequested: boolean;
  readonly resultUrl: string | null;
}

export type ExportOutcome =
  | {
      readonly kind: 'file';
      readonly blob: Blob;
      readonly filename: string;
      readonly report: ExportReport | null;
    }
  | { readonly kind: 'job'; readonly job: Job };

export const REPORT_HEADER = 'X-Jetfield-Report';
const FINAL: ReadonlySet<JobStatus> = new Set(['done', 'failed', 'cancelled']);

export function isFinal(job: Job): boolean {
  return FINAL.has(job.status);
}

/** The fields of a job snapshot (`/api/jobs/{id}`, also what starting a projection answers). */
export const JOB_SHAPE = {
  id: 'string',
  kind: 'string',
  status: 'string',
  progress: 'number',
  etaSeconds: 'number?',
  elapsedSeconds: 'number',
  report: 'object?',
  error: 'string?',
  filename: 'string?',
  cancelRequested: 'boolean',
  resultUrl: 'string?',
} as const;

function job(value: unknown): Job {
  const j = expectShape<Job>(value, JOB_SHAPE, 'job');
  if (!FINAL.has(j.status) && j.status !== 'queued' && j.status !== 'running') {
    throw new ApiError(
      0,
      `malformed response from the server: unknown job status ${JSON.stringify(j.status)}`,
    );
  }
  return j;
}

/** The file name of a Content-Disposition header (`attachment; filename="a.fga"`), or null. */
export function dispositionFilename(header: string | null): string | null {
  if (header === null) return null;
  const star = /filename\*=UTF-8''([^;]+)/i.exec(header);
  if (star) return decodeURIComponent(star[1].trim());
  const plain = /filename="?([^";]+)"?/i.exec(header);
  return plain ? plain[1].trim() : null;
}

function parseReport(header: string | null): ExportReport | null {
  if (header === null) return null;
  try {
    const value: unknown = JSON.parse(header);
    return typeof value === 'object' && value !== null ? (value as ExportReport) : null;
  } catch {
    return null;
  }
}

export class ExportsClient {
  private readonly baseUrl: string;
  private readonly fetchImpl: FetchLike;

  constructor(options: ClientOptions = {}) {
    ({ baseUrl: this.baseUrl, fetch: this.fetchImpl } = resolveOptions(options));
  }

  /** What the server can export, the host axis presets, VDB availability and the size limits. */
  async formats(): Promise<ExportFormats> {
    const body = await readJson(
      await send(this.fetchImpl, `${this.baseUrl}/api/exports/formats`, { method: 'GET' }),
    );
    const formats = expectShape<ExportFormats>(
      body,
      {
        formats: 'array',
        presets: 'array',
        vdb: 'object',
        jobThresholdVoxels: 'number',
        maxVoxels: 'number',
        maxResolution: 'number',
      },
      'formats',
    );
    for (const f of formats.formats) {
      expectShape(
        f,
        {
          id: 'string',
          extension: 'string',
          label: 'string',
          kind: 'string',
          needs3D: 'boolean',
          available: 'boolean',
          reason: 'string',
          notes: 'string',
        },
        'format',
      );
    }
    for (const p of formats.presets) {
      expectShape(
        p,
        {
          id: 'string',
          description: 'string',
          upAxis: 'string',
          units: 'string',
          lengthScale: 'number',
          axisMap: 'array',
        },
        'preset',
      );
    }
    return formats;
  }

  /** Start an export: the file itself (small grids, particle lists) or a job to follow. */
  async start(request: ExportRequest, signal?: AbortSignal): Promise<ExportOutcome> {
    const response = await send(this.fetchImpl, `${this.baseUrl}/api/exports`, {
      ...jsonInit('POST', request),
      signal,
    });
    if (response.status === 202) return { kind: 'job', job: job(await readJson(response)) };
    const filename =
      dispositionFilename(response.headers.get('Content-Disposition')) ?? `field.${request.format}`;
    return {
      kind: 'file',
      blob: await response.blob(),
      filename,
      report: parseReport(response.headers.get(REPORT_HEADER)),
    };
  }

  async job(id: string): Promise<Job> {
    return job(
      await readJson(
        await send(this.fetchImpl, `${this.baseUrl}/api/jobs/${encodeURIComponent(id)}`, {
          method: 'GET',
        }),
      ),
    );
  }

  /** Cancel a queued or running job (or remove a finished one with its file). */
  async cancel(id: string): Promise<Job> {
    return job(
      await readJson(
        await send(this.fetchImpl, `${this.baseUrl}/api/jobs/${encodeURIComponent(id)}`, {
          method: 'DELETE',
        }),
      ),
    );
  }

  /** URL of a finished job's file (the server sends it as an attachment). */
  resultUrl(id: string): string {
    return `${this.baseUrl}/api/jobs/${encodeURIComponent(id)}/result`;
  }
}
