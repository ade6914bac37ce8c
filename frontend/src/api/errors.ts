import type { ErrorDetail } from './types';

/** A failed API call. `status` is 0 when the server could not be reached. */
export class ApiError extends Error {
  constructor(
    readonly status: number,
    message: string,
    readonly path = '',
  ) {
    super(message);
    this.name = 'ApiError';
  }

  /** "message (at /scene/particles/0/sigma)" — what the page shows. */
  describe(): string {
    const where = this.path ? ` (at ${this.path})` : '';
    const code = this.status ? `server error ${this.status}: ` : '';
    return `${code}${this.message}${where}`;
  }
}

function isErrorDetail(value: unknown): value is ErrorDetail {
  if (typeof value !== 'object' || value === null) return false;
  const v = value as Record<string, unknown>;
  return typeof v.message === 'string' && typeof v.path === 'string';
}

/** Turn a non-2xx response into an ApiError, whatever its body looks like. */
export async function errorFromResponse(response: Response): Promise<ApiError> {
  const fallback = `${response.statusText || 'request failed'}`.trim();
  let body: unknown;
  try {
    body = await response.json();
  } catch {
    return new ApiError(response.status, fallback);
  }
  const detail = (body as { detail?: unknown } | null)?.detail;
  if (isErrorDetail(detail)) return new ApiError(response.status, detail.message, detail.path);
  if (typeof detail === 'string') return new ApiError(response.status, detail);
  return new ApiError(response.status, fallback);
}
