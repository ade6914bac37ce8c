/**
 * Typed client of `POST /api/dynamics` (every frame of a run of the particles' Hamiltonian motion)
 * and `POST /api/sequences` (a frame range of the moving field, as a job followed through
 * ExportsClient's `/api/jobs/{id}` calls).
 */
import { ApiError } from './errors';
import type { Job } from './exportsClient';
import { JOB_SHAPE } from './exportsClient';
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

export interface DynamicsRequest {
  scene: JetfieldScene;
  duration: number;
  steps: number;
  blend?: number;
}

/** A run: F = steps + 1 frames, the designed state first. */
export interface DynamicsRun {
  readonly t: readonly number[];
  /** (F, n, d) positions. */
  readonly q: readonly (readonly (readonly number[])[])[];
  readonly p: readonly (readonly (readonly number[])[])[];
  /** (F, n, d, d). */
  readonly mu: readonly (readonly (readonly (readonly number[])[])[])[];
  readonly energy: readonly number[];
  readonly sigma: number;
  readonly a: number;
  readonly blend: number;
  readonly energySummary: {
    readonly start: number;
    readonly end: number;
    readonly relativeDrift: number;
  };
  readonly warnings: readonly string[];
}

export interface SequenceRequest {
  scene: JetfieldScene;
  format: 'npz' | 'fga' | 'vf' | 'vdb' | 'vti';
  resolution: number[];
  bounds?: { min: number[]; max: number[] };
  preset?: string;
  first?: number;
  last?: number;
  fps?: number;
  motion?: 'timeline' | 'dynamics';
  stepsPerFrame?: number;
  blend?: number;
  packaging?: 'zip' | 'stack';
}

export class DynamicsClient {
  private readonly baseUrl: string;
  private readonly fetchImpl: FetchLike;

  constructor(options: ClientOptions = {}) {
    ({ baseUrl: this.baseUrl, fetch: this.fetchImpl } = resolveOptions(options));
  }

  /** Run the dynamics; every frame comes back (a 4xx names the field it refuses). */
  async run(request: DynamicsRequest, signal?: AbortSignal): Promise<DynamicsRun> {
    const body = await readJson(
      await send(this.fetchImpl, `${this.baseUrl}/api/dynamics`, {
        ...jsonInit('POST', request),
        signal,
      }),
    );
    const run = expectShape<DynamicsRun>(
      body,
      {
        t: 'array',
        q: 'array',
        p: 'array',
        mu: 'array',
        energy: 'array',
        sigma: 'number',
        a: 'number',
        blend: 'number',
        energySummary: 'object',
        warnings: 'array',
      },
      'dynamics run',
    );
    if (run.q.length !== run.t.length || run.energy.length !== run.t.length) {
      throw new ApiError(0, 'malformed response from the server: frames of different lengths');
    }
    return run;
  }

  /** Start a sequence export; follow the job with ExportsClient.job / cancel. */
  async startSequence(request: SequenceRequest, signal?: AbortSignal): Promise<Job> {
    const body = await readJson(
      await send(this.fetchImpl, `${this.baseUrl}/api/sequences`, {
        ...jsonInit('POST', request),
        signal,
      }),
    );
    return expectShape<Job>(body, JOB_SHAPE, 'job');
  }
}
