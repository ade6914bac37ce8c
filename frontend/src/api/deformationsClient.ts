/**
 * Typed client of the frame deformation workflow (docs/api.md, Deformations): the frame file
 * uploaded through `POST /api/fields` (its id), then `POST /api/deformations` (a job: the frame
 * moved by the scene's flow over T, written in the input's format) and `/api/jobs/{id}` for
 * progress, cancel and the deformed file.
 */
import type { JetfieldScene } from '../model/generated/scene';
import { ApiError } from './errors';
import { ExportsClient, JOB_SHAPE, type Job } from './exportsClient';
import {
  base64Bytes,
  type ClientOptions,
  expectShape,
  type FetchLike,
  jsonInit,
  readJson,
  resolveOptions,
  send,
} from './http';

export type FrameFormatId = 'npz' | 'vti' | 'vdb';

/** What the editor reads of an uploaded frame's answer. */
export interface UploadedFrame {
  readonly id: string;
  readonly dim: number;
  readonly resolution: readonly number[];
  readonly boundsMin: readonly number[];
  readonly boundsMax: readonly number[];
  readonly scalars?: readonly { name: string; min: number; max: number }[];
  readonly hasVelocity?: boolean;
}

export interface DeformationRequest {
  scene: JetfieldScene;
  /** An id from POST /api/fields. */
  field: string;
  time: number;
  steps?: number;
  method?: 'grid' | 'exact';
  format?: FrameFormatId;
}

export interface PreviewRequest {
  scene: JetfieldScene;
  field: string;
  time: number;
  steps?: number;
  scalar?: string;
  /** [width, height] of the image. */
  resolution?: [number, number];
  axis?: 'x' | 'y' | 'z';
  index?: number;
}

/** A preview slice: pixel (iu, iv) at values[iv * width + iu], row 0 at the low end of v. */
export interface PreviewImage {
  readonly scalar: string;
  readonly width: number;
  readonly height: number;
  readonly uRange: readonly [number, number];
  readonly vRange: readonly [number, number];
  readonly values: Float32Array;
}

/** The job's report (docs/api.md); the fields the dialog shows are typed. */
export interface DeformationReport {
  readonly time: number;
  readonly steps: number;
  readonly method?: string;
  readonly interpolation?: string;
  readonly detQ?: { readonly min: number; readonly max: number };
  readonly maxDisplacement?: number;
  readonly mass?: Readonly<
    Record<string, { before: number; after: number; relativeChange: number }>
  >;
  readonly divergence?: {
    before: { max: number; mean: number };
    after: { max: number; mean: number };
  } | null;
  readonly map?: { maxError: number; mapTolerance: number } | null;
  readonly filename?: string;
  readonly [key: string]: unknown;
}

export class DeformationsClient {
  private readonly baseUrl: string;
  private readonly fetchImpl: FetchLike;
  private readonly jobs: ExportsClient;

  constructor(options: ClientOptions = {}) {
    ({ baseUrl: this.baseUrl, fetch: this.fetchImpl } = resolveOptions(options));
    this.jobs = new ExportsClient(options);
  }

  /** Upload a frame file; the server keeps it a while under the answer's id. */
  async uploadFrame(
    bytes: Uint8Array,
    format: FrameFormatId,
    name: string,
  ): Promise<UploadedFrame> {
    const query = new URLSearchParams({ format, name });
    const init: RequestInit = {
      method: 'POST',
      headers: { 'Content-Type': 'application/octet-stream' },
      body: new Blob([new Uint8Array(bytes)]),
    };
    const body = await readJson(
      await send(this.fetchImpl, `${this.baseUrl}/api/fields?${query}`, init),
    );
    return expectShape<UploadedFrame>(
      body,
      { id: 'string', dim: 'number', resolution: 'array', boundsMin: 'array', boundsMax: 'array' },
      'field',
    );
  }

  /** One slice of the frame deformed over `time` (0: as it is), decoded. */
  async preview(request: PreviewRequest): Promise<PreviewImage> {
    const response = await send(
      this.fetchImpl,
      `${this.baseUrl}/api/deformations/preview`,
      jsonInit('POST', request),
    );
    const body = expectShape<PreviewImage & { values: string }>(
      await readJson(response),
      { scalar: 'string', width: 'number', height: 'number', uRange: 'array', vRange: 'array' },
      'preview',
    );
    const bytes = base64Bytes(body.values);
    const count = body.width * body.height;
    if (bytes.length !== 4 * count)
      throw new ApiError(0, `malformed response from the server: ${bytes.length} bytes of values`);
    const view = new DataView(bytes.buffer);
    const values = Float32Array.from({ length: count }, (_, k) => view.getFloat32(4 * k, true));
    return { ...body, values };
  }

  /** Start deforming an uploaded frame (202: the job). */
  async start(request: DeformationRequest): Promise<Job> {
    const response = await send(
      this.fetchImpl,
      `${this.baseUrl}/api/deformations`,
      jsonInit('POST', request),
    );
    return expectShape<Job>(await readJson(response), JOB_SHAPE, 'job');
  }

  job(id: string): Promise<Job> {
    return this.jobs.job(id);
  }

  cancel(id: string): Promise<Job> {
    return this.jobs.cancel(id);
  }

  resultUrl(id: string): string {
    return this.jobs.resultUrl(id);
  }
}
