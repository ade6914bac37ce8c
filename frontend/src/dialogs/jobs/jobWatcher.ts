/**
 * Follow a background export job: poll `/api/jobs/{id}` until it is done, failed or cancelled,
 * reporting every snapshot; and the progress line the Export dialog shows.
 */
import { type ExportsClient, isFinal, type Job } from '../../api/exportsClient';

export type Sleep = (ms: number) => Promise<void>;

export interface WatchOptions {
  onUpdate(job: Job): void;
  /** Poll interval in ms (default 400). */
  intervalMs?: number;
  /** Waits between polls (injected in tests). */
  sleep?: Sleep;
  /** Stop polling (the job itself keeps running; cancel it with ExportsClient.cancel). */
  signal?: AbortSignal;
}

const realSleep: Sleep = (ms) => new Promise((resolve) => globalThis.setTimeout(resolve, ms));

/** Poll until the job is final (returns it) or `signal` aborts (returns the last snapshot). */
export async function watchJob(
  client: Pick<ExportsClient, 'job'>,
  first: Job,
  options: WatchOptions,
): Promise<Job> {
  const sleep = options.sleep ?? realSleep;
  const interval = options.intervalMs ?? 400;
  let current = first;
  options.onUpdate(current);
  while (!isFinal(current) && !options.signal?.aborted) {
    await sleep(interval);
    if (options.signal?.aborted) break;
    current = await client.job(current.id);
    options.onUpdate(current);
  }
  return current;
}

/** "1 min 5 s", "12 s", "< 1 s". */
export function formatDuration(seconds: number): string {
  if (!(seconds >= 0.5)) return '< 1 s';
  const total = Math.round(seconds);
  const minutes = Math.floor(total / 60);
  const rest = total % 60;
  return minutes > 0 ? `${minutes} min ${rest} s` : `${rest} s`;
}

/** The progress line: "Running: 42% — about 12 s left", "Queued", "Done in 3 s", ... */
export function progressText(job: Job): string {
  const percent = `${Math.floor(Math.max(0, Math.min(1, job.progress)) * 100)}%`;
  switch (job.status) {
    case 'queued':
      return 'Queued: waiting for a free worker';
    case 'running': {
      if (job.cancelRequested) return `Cancelling at ${percent}…`;
      const eta =
        job.etaSeconds === null
          ? 'estimating time left'
          : `about ${formatDuration(job.etaSeconds)} left`;
      return `Running: ${percent} — ${eta}`;
    }
    case 'done':
      return `Done in ${formatDuration(job.elapsedSeconds)}`;
    case 'cancelled':
      return `Cancelled at ${percent}`;
    case 'failed':
      return `Failed: ${job.error ?? 'unknown error'}`;
  }
}
