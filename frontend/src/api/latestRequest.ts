import { Emitter } from '../model/emitter';
import { isAbortError } from './client';
import { ApiError } from './errors';

export interface LatestRequestEvents<T> {
  pending: { revision: number };
  result: { revision: number; value: T };
  error: { revision: number; error: ApiError };
}

export type Job<I, T> = (input: I, signal: AbortSignal) => Promise<T>;

/**
 * Runs one job at a time per input revision: a newer request aborts the older one, and a
 * result that arrives for a superseded revision is dropped.
 */
export class LatestRequest<I, T> {
  readonly events = new Emitter<LatestRequestEvents<T>>();
  private latest = -Infinity;
  private controller: AbortController | null = null;

  constructor(private readonly job: Job<I, T>) {}

  /** The newest revision asked for. */
  get revision(): number {
    return this.latest;
  }

  /** Start the job for `input` at `revision`; older revisions than the newest are ignored. */
  request(input: I, revision: number): Promise<void> {
    if (revision <= this.latest) return Promise.resolve();
    this.cancel();
    this.latest = revision;
    const controller = new AbortController();
    this.controller = controller;
    this.events.emit('pending', { revision });
    return this.job(input, controller.signal)
      .then(
        (value) => {
          if (revision === this.latest) this.events.emit('result', { revision, value });
        },
        (error: unknown) => {
          if (isAbortError(error) || revision !== this.latest) return;
          const apiError =
            error instanceof ApiError
              ? error
              : new ApiError(0, String((error as Error)?.message ?? error));
          this.events.emit('error', { revision, error: apiError });
        },
      )
      .finally(() => {
        if (this.controller === controller) this.controller = null;
      });
  }

  /** Mark `revision` as the newest without a job (nothing to compute): drops older results. */
  skip(revision: number): void {
    if (revision <= this.latest) return;
    this.cancel();
    this.latest = revision;
  }

  /** Abort the request in flight, if any. */
  cancel(): void {
    this.controller?.abort();
    this.controller = null;
  }
}
