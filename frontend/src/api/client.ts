import type { SceneDocument } from '../model/scene';
import { ApiError, errorFromResponse } from './errors';
import type { HealthResult, StreamlinesResult } from './types';
import { parseStreamlines } from './validate';

export type FetchLike = (input: string, init?: RequestInit) => Promise<Response>;

export interface ApiClientOptions {
  /** Prefix of every URL; "" means the page's own origin. */
  baseUrl?: string;
  fetch?: FetchLike;
}

export interface StreamlinesOptions {
  maxLines?: number;
  seed?: number;
  signal?: AbortSignal;
}

export function isAbortError(error: unknown): boolean {
  return error instanceof Error && error.name === 'AbortError';
}

/** The backend's JSON API. Every failure is an ApiError (aborts rethrow the AbortError). */
export class ApiClient {
  private readonly baseUrl: string;
  private readonly fetchImpl: FetchLike;

  constructor(options: ApiClientOptions = {}) {
    this.baseUrl = (options.baseUrl ?? '').replace(/\/$/, '');
    this.fetchImpl = options.fetch ?? ((input, init) => globalThis.fetch(input, init));
  }

  async health(): Promise<HealthResult> {
    const body = await this.request('/api/health', { method: 'GET' });
    if ((body as HealthResult | null)?.status !== 'ok')
      throw new ApiError(0, 'server is not healthy');
    return body as HealthResult;
  }

  async streamlines(
    scene: SceneDocument,
    options: StreamlinesOptions = {},
  ): Promise<StreamlinesResult> {
    const payload = { scene, maxLines: options.maxLines, seed: options.seed };
    const body = await this.request('/api/streamlines', {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify(payload),
      signal: options.signal,
    });
    return parseStreamlines(body, scene.dim);
  }

  private async request(path: string, init: RequestInit): Promise<unknown> {
    let response: Response;
    try {
      response = await this.fetchImpl(this.baseUrl + path, init);
    } catch (error) {
      if (isAbortError(error)) throw error;
      throw new ApiError(0, `cannot reach the server (${(error as Error).message})`);
    }
    if (!response.ok) throw await errorFromResponse(response);
    try {
      return await response.json();
    } catch (error) {
      if (isAbortError(error)) throw error;
      throw new ApiError(response.status, 'malformed response from the server: body is not JSON');
    }
  }
}
