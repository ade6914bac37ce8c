/**
 * `.jetz` particle files (the compact file of a projection) opened as scenes: the server reads
 * the file with jetsolve's own reader and answers a scene document of free particles.
 */
import { type ClientOptions, type FetchLike, readJson, resolveOptions, send } from './http';

export class JetzClient {
  private readonly baseUrl: string;
  private readonly fetchImpl: FetchLike;

  constructor(options: ClientOptions = {}) {
    ({ baseUrl: this.baseUrl, fetch: this.fetchImpl } = resolveOptions(options));
  }

  /** The scene document of a .jetz file (not yet checked by the editor: the caller does it). */
  async sceneOf(file: Blob, name: string): Promise<unknown> {
    const init: RequestInit = {
      method: 'POST',
      headers: { 'Content-Type': 'application/octet-stream' },
      body: file,
    };
    const query = new URLSearchParams({ name });
    return readJson(await send(this.fetchImpl, `${this.baseUrl}/api/jetz/scene?${query}`, init));
  }
}

/** True for a file name the editor opens through the server as a .jetz particle file. */
export function isJetzFile(name: string): boolean {
  return name.toLowerCase().endsWith('.jetz');
}
