/**
 * The one fetch helper of the HTTP clients (presets, exports, projection): every failure becomes an
 * ApiError with the server's message and JSON pointer (`{"detail": {"path", "message"}}`), and
 * answers are checked for the fields the callers read before they are used.
 */
import { ApiError, errorFromResponse } from './errors';

export type FetchLike = (input: string, init?: RequestInit) => Promise<Response>;

export interface ClientOptions {
  /** Prefix of every URL; "" means the page's own origin. */
  baseUrl?: string;
  fetch?: FetchLike;
}

export function resolveOptions(options: ClientOptions): { baseUrl: string; fetch: FetchLike } {
  return {
    baseUrl: (options.baseUrl ?? '').replace(/\/$/, ''),
    fetch: options.fetch ?? ((input, init) => globalThis.fetch(input, init)),
  };
}

/** Fetch and return the Response when it is 2xx; otherwise throw the server's error. */
export async function send(
  fetchImpl: FetchLike,
  url: string,
  init: RequestInit = {},
): Promise<Response> {
  let response: Response;
  try {
    response = await fetchImpl(url, init);
  } catch (error) {
    if (error instanceof Error && error.name === 'AbortError') throw error;
    throw new ApiError(0, `cannot reach the server (${(error as Error).message})`);
  }
  if (!response.ok) throw await errorFromResponse(response);
  return response;
}

/** The JSON body of a 2xx response. */
export async function readJson(response: Response): Promise<unknown> {
  try {
    return await response.json();
  } catch {
    throw new ApiError(response.status, 'malformed response from the server: body is not JSON');
  }
}

/** The bytes of a base64 field of an answer (a file or packed float32 values). */
export function base64Bytes(text: string): Uint8Array<ArrayBuffer> {
  const binary = atob(text);
  const out = new Uint8Array(new ArrayBuffer(binary.length));
  for (let i = 0; i < binary.length; i++) out[i] = binary.charCodeAt(i);
  return out;
}

export function jsonInit(method: string, body: unknown): RequestInit {
  return { method, headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) };
}

type Kind =
  'string' | 'number' | 'boolean' | 'object' | 'array' | 'string?' | 'number?' | 'object?';

function hasKind(value: unknown, kind: Kind): boolean {
  const optional = kind.endsWith('?');
  if (optional && value === null) return true;
  const base = optional ? kind.slice(0, -1) : kind;
  if (base === 'array') return Array.isArray(value);
  if (base === 'object')
    return typeof value === 'object' && value !== null && !Array.isArray(value);
  return typeof value === base;
}

/**
 * Check that `value` is an object whose listed fields have the given kinds ("string?" allows
 * null); throw an ApiError naming the first field that does not. Returns `value` typed as `T`.
 */
export function expectShape<T>(value: unknown, fields: Record<string, Kind>, what: string): T {
  if (!hasKind(value, 'object'))
    throw new ApiError(0, `malformed response from the server: ${what} is not an object`);
  const record = value as Record<string, unknown>;
  for (const [key, kind] of Object.entries(fields)) {
    if (!hasKind(record[key], kind)) {
      throw new ApiError(
        0,
        `malformed response from the server: ${what}.${key} is not ` +
          `${kind.replace('?', ' or null')}`,
      );
    }
  }
  return value as T;
}
