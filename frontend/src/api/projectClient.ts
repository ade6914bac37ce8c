/**
 * Typed client of the projection workflow: `POST /api/fields` (import a field file and preview it),
 * `GET /api/fields/{id}/slice` (another slice), `POST /api/projections?field=<id>` (the fit, a
 * background job), `/api/jobs/{id}` (progress, cancel) and the fitted scene.
 */
import { ApiError } from './errors';
import { ExportsClient, type Job, JOB_SHAPE } from './exportsClient';
import {
  base64Bytes,
  type ClientOptions,
  expectShape,
  type FetchLike,
  readJson,
  resolveOptions,
  send,
} from './http';

export type FieldFormat = 'npz' | 'vti' | 'vdb' | 'fga' | 'vf';
export type AxisName = 'x' | 'y' | 'z';

/**
 * A small image of one scalar: `levels[iv * width + iu]` in 0..255, value = min + level / 255 (max
 * - min).
 */
export interface ScalarImage {
  readonly width: number;
  readonly height: number;
  readonly min: number;
  readonly max: number;
  /** Signed quantity spanning [-m, m]. */
  readonly symmetric: boolean;
  readonly levels: readonly number[];
}

/** Where a slice lies in the field's grid and which world axes its image spans. */
export interface SlicePlacement {
  readonly axis: AxisName;
  readonly index: number;
  readonly count: number;
  readonly coordinate: number;
  readonly uAxis: AxisName;
  readonly vAxis: AxisName;
  readonly uRange: readonly [number, number];
  readonly vRange: readonly [number, number];
}

export interface FieldSlice extends SlicePlacement {
  readonly speed: ScalarImage;
  readonly divergence: ScalarImage;
  /** Polylines in the slice's (u, v) coordinates. */
  readonly streamlines: readonly { readonly points: readonly (readonly number[])[] }[];
}

export interface FieldPreview {
  readonly id: string;
  readonly format: FieldFormat;
  readonly name: string;
  readonly dim: 2 | 3;
  readonly resolution: readonly number[];
  readonly boundsMin: readonly number[];
  readonly boundsMax: readonly number[];
  readonly spacing: readonly number[];
  readonly maxSpeed: number;
  readonly meanSpeed: number;
  readonly divergence: {
    readonly fdMax: number;
    readonly fdMean: number;
    readonly relative: number;
  };
  readonly bytes: number;
  readonly expiresInSeconds: number;
  readonly slice: FieldSlice;
  readonly warnings: readonly string[];
}

export interface ErrorMetrics {
  readonly relativeL2: number;
  readonly rms: number;
  readonly max: number;
  readonly percentiles: Readonly<Record<string, number>>;
}

export interface SweepRow {
  readonly sigma: number;
  readonly ratio: number;
  readonly holdoutError: number;
  readonly trainError: number;
  /** null when the solver gives none (CG). */
  readonly condition: number | null;
  readonly converged?: boolean;
  readonly iterations?: number;
}

/**
 * One way of storing the field in the .jetz file's bytes (jetsolve.fit.baselines): the particles,
 * the grid resampled linearly or with cubic splines, zfp; errors over every sample.
 */
export interface ComparisonRow {
  readonly method: string;
  readonly bytes: number;
  readonly relative_l2: number;
  /** Largest component error. */
  readonly max_abs: number;
  readonly p50: number;
  readonly p90: number;
  readonly p99: number;
  readonly divergence_mean: number;
  readonly divergence_max: number;
  /** The coarse grid of a resample. */
  readonly resolution?: readonly number[];
  /** zfp's bits per value. */
  readonly rate?: number;
}

/**
 * |u_fit - u| at every sample of a 3D field, 8-bit: `levels` is base64 of the bytes in C order
 * (`[(i * ny + j) * nz + k]` of `resolution`), value = level / 255 * max. Each voxel holds the
 * largest error of `block` samples along each axis (1 when the field is small enough).
 */
export interface ErrorVolume {
  readonly resolution: readonly [number, number, number];
  readonly fieldResolution: readonly [number, number, number];
  readonly block: readonly [number, number, number];
  readonly boundsMin: readonly [number, number, number];
  readonly boundsMax: readonly [number, number, number];
  readonly max: number;
  readonly encoding: 'uint8-base64';
  readonly levels: string;
}

/** The .jetz file of a finished projection, inline. */
export interface JetzFile {
  readonly filename: string;
  readonly mediaType: string;
  readonly bytes: number;
  readonly base64: string;
}

/** The report of a projection job (the CLI's report plus the sweep and the error slice). */
export interface ProjectionReport extends ErrorMetrics {
  readonly layout: string;
  readonly order: number;
  readonly particles: number;
  readonly sigma: number;
  readonly sigmaRange: readonly [number, number];
  readonly spacing: number;
  readonly divergence: {
    readonly inputFdMax: number;
    readonly inputFdMean: number;
    readonly outputAnalyticMax: number;
    /** Grid samples the analytic divergence was taken at (a sub-grid of large grids). */
    readonly outputAnalyticSamples?: number;
    readonly outputFdMax: number;
    readonly outputFdMean: number;
  };
  readonly bytes: {
    /** The .jetz file (real bytes, header and zip included). */
    readonly jetz?: number;
    /** The raw float32 samples of the input grid. */
    readonly raw?: number;
    readonly sceneJson: number;
    readonly particleFloat32: number;
    readonly gridFloat32: number;
  };
  /** Raw float32 samples / .jetz bytes. */
  readonly compressionRatio: number;
  readonly comparison?: readonly ComparisonRow[];
  /** One line: who keeps the least error at this size. */
  readonly verdict?: string;
  readonly jetz?: JetzFile;
  readonly storage?: {
    readonly format: string;
    readonly layout: string;
    readonly precision: string;
    /** float32 mantissa bits kept (23: all; fewer when a ratio fit rounded to its budget). */
    readonly mantissaBits?: number;
    readonly addedRelativeL2: number;
  };
  readonly convergence?: {
    readonly converged: boolean;
    readonly reason: string;
    readonly iterations: number;
  };
  /** A ratio fit: the ratio asked for and what was tried. */
  readonly ratio?: {
    readonly target: number;
    readonly budget: number;
    readonly file: number;
    readonly achieved: number;
  };
  readonly condition: number | null;
  readonly method: string;
  readonly seconds: number;
  readonly baseline: ErrorMetrics & {
    readonly resolution: readonly number[];
    readonly floats: number;
    readonly bytes?: number;
    readonly divergenceFdMax?: number;
    readonly divergenceFdMean?: number;
  };
  readonly sweep: readonly SweepRow[];
  readonly errorSlice: SlicePlacement & { readonly image: ScalarImage };
  /** 3D fields: every slice of the error, sliced in the browser. */
  readonly errorVolume?: ErrorVolume;
}

const IMAGE = {
  width: 'number',
  height: 'number',
  min: 'number',
  max: 'number',
  symmetric: 'boolean',
  levels: 'array',
} as const;

function checkImage(value: unknown, what: string): void {
  const image = expectShape<ScalarImage>(value, IMAGE, what);
  if (image.levels.length !== image.width * image.height) {
    throw new ApiError(
      0,
      `malformed response from the server: ${what}.levels has ${image.levels.length} values, not ` +
        `${image.width} × ${image.height}`,
    );
  }
}

function fieldSlice(value: unknown): FieldSlice {
  const s = expectShape<FieldSlice>(
    value,
    {
      axis: 'string',
      index: 'number',
      count: 'number',
      uAxis: 'string',
      vAxis: 'string',
      uRange: 'array',
      vRange: 'array',
      speed: 'object',
      divergence: 'object',
      streamlines: 'array',
    },
    'slice',
  );
  checkImage(s.speed, 'slice.speed');
  checkImage(s.divergence, 'slice.divergence');
  return s;
}

/** The report of a finished projection job, checked for what the dialog reads. */
export function projectionReport(value: unknown): ProjectionReport {
  const r = expectShape<ProjectionReport>(
    value,
    {
      relativeL2: 'number',
      rms: 'number',
      max: 'number',
      particles: 'number',
      sigma: 'number',
      divergence: 'object',
      bytes: 'object',
      baseline: 'object',
      sweep: 'array',
      errorSlice: 'object',
    },
    'report',
  );
  expectShape(
    r.baseline,
    { relativeL2: 'number', rms: 'number', max: 'number', resolution: 'array', floats: 'number' },
    'report.baseline',
  );
  checkImage(r.errorSlice.image, 'report.errorSlice.image');
  if (r.errorVolume !== undefined) checkErrorVolume(r.errorVolume);
  return r;
}

/** The bytes a base64 text holds. */
function base64Length(text: string): number {
  const padding = text.endsWith('==') ? 2 : text.endsWith('=') ? 1 : 0;
  return (text.length / 4) * 3 - padding;
}

function checkErrorVolume(value: unknown): void {
  const v = expectShape<ErrorVolume>(
    value,
    {
      resolution: 'array',
      fieldResolution: 'array',
      block: 'array',
      boundsMin: 'array',
      boundsMax: 'array',
      max: 'number',
      encoding: 'string',
      levels: 'string',
    },
    'report.errorVolume',
  );
  const bad = (why: string) => new ApiError(0, `malformed response from the server: ${why}`);
  if (v.encoding !== 'uint8-base64')
    throw bad(`report.errorVolume.encoding is ${JSON.stringify(v.encoding)}, not uint8-base64`);
  const sides = [v.resolution, v.fieldResolution, v.block, v.boundsMin, v.boundsMax];
  if (sides.some((a) => a.length !== 3 || a.some((n) => typeof n !== 'number')))
    throw bad('report.errorVolume needs 3 numbers per axis');
  const [nx, ny, nz] = v.resolution;
  if (v.levels.length % 4 !== 0 || base64Length(v.levels) !== nx * ny * nz)
    throw bad(`report.errorVolume.levels does not hold ${nx} × ${ny} × ${nz} bytes`);
}

/** The bytes of the report's .jetz file, or null when it has none. */
export function jetzBytes(report: ProjectionReport): Uint8Array<ArrayBuffer> | null {
  const file = report.jetz;
  if (!file || typeof file.base64 !== 'string') return null;
  return base64Bytes(file.base64);
}

/** The format of a file name by extension, or null. */
export function formatOfFile(name: string): FieldFormat | null {
  const match = /\.(npz|vti|vdb|fga|vf)$/i.exec(name.trim());
  return match ? (match[1].toLowerCase() as FieldFormat) : null;
}

export class ProjectClient {
  private readonly baseUrl: string;
  private readonly fetchImpl: FetchLike;
  private readonly jobs: ExportsClient;

  constructor(options: ClientOptions = {}) {
    ({ baseUrl: this.baseUrl, fetch: this.fetchImpl } = resolveOptions(options));
    this.jobs = new ExportsClient(options);
  }

  /** Upload a field file; the server keeps it (for a while) and answers with its preview. */
  async importField(file: Blob, format: FieldFormat, name: string): Promise<FieldPreview> {
    const query = new URLSearchParams({ format, name });
    const init: RequestInit = {
      method: 'POST',
      headers: { 'Content-Type': 'application/octet-stream' },
      body: file,
    };
    const body = await readJson(
      await send(this.fetchImpl, `${this.baseUrl}/api/fields?${query}`, init),
    );
    const preview = expectShape<FieldPreview>(
      body,
      {
        id: 'string',
        dim: 'number',
        resolution: 'array',
        boundsMin: 'array',
        boundsMax: 'array',
        maxSpeed: 'number',
        meanSpeed: 'number',
        divergence: 'object',
        slice: 'object',
        warnings: 'array',
      },
      'field',
    );
    fieldSlice(preview.slice);
    return preview;
  }

  async slice(fieldId: string, axis: AxisName, index?: number): Promise<FieldSlice> {
    const query = new URLSearchParams({ axis });
    if (index !== undefined) query.set('index', String(index));
    const url = `${this.baseUrl}/api/fields/${encodeURIComponent(fieldId)}/slice?${query}`;
    return fieldSlice(await readJson(await send(this.fetchImpl, url, { method: 'GET' })));
  }

  /**
   * Start fitting an imported field; `query` holds the options (dialogs/project/projectOptions.ts).
   */
  async start(fieldId: string, query: URLSearchParams): Promise<Job> {
    const params = new URLSearchParams(query);
    params.set('field', fieldId);
    const response = await send(this.fetchImpl, `${this.baseUrl}/api/projections?${params}`, {
      method: 'POST',
    });
    return expectShape<Job>(await readJson(response), JOB_SHAPE, 'job');
  }

  job(id: string): Promise<Job> {
    return this.jobs.job(id);
  }

  cancel(id: string): Promise<Job> {
    return this.jobs.cancel(id);
  }

  /** The fitted scene document of a finished job (checked by the scene loader, not here). */
  async scene(job: Job): Promise<unknown> {
    const url = job.resultUrl ?? this.jobs.resultUrl(job.id);
    return readJson(
      await send(this.fetchImpl, url.startsWith('/') ? `${this.baseUrl}${url}` : url, {
        method: 'GET',
      }),
    );
  }
}
