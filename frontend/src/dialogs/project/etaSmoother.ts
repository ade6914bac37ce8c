/**
 * A steady time-left for the projection's progress line. The server's estimate jumps with the
 * stages of a fit (8 s, 16 s, 8 s); the job's average rate so far (elapsed x (1 - p) / p) is
 * steadier, and blending each new estimate into the previous one counted down by the time that
 * passed keeps the line from jumping. Wraps the jobs client the progress view polls. Pure logic.
 */
import type { Job } from '../../api/exportsClient';
import type { JobsApi } from '../jobs/jobProgressView';

/** Weight of a new estimate against the previous one counted down. */
const BLEND = 0.3;
/** Below this progress the average rate says little: the server's estimate is used. */
const MIN_PROGRESS = 0.02;

export class EtaSmoother {
  private last: { id: string; elapsed: number; eta: number } | null = null;

  /** The job with its time left smoothed (null stays null: the server is still estimating). */
  smooth(job: Job): Job {
    if (job.status !== 'running') {
      this.last = null;
      return job;
    }
    // no estimate from the server yet: nothing to steady
    if (job.etaSeconds === null) return job;
    const p = Math.max(0, Math.min(1, job.progress));
    const byRate =
      p >= MIN_PROGRESS && job.elapsedSeconds > 0 ? (job.elapsedSeconds * (1 - p)) / p : null;
    const fresh = byRate ?? job.etaSeconds;
    if (!Number.isFinite(fresh)) return job;
    const last = this.last?.id === job.id ? this.last : null;
    const countedDown = last ? Math.max(0, last.eta - (job.elapsedSeconds - last.elapsed)) : null;
    const eta = countedDown === null ? fresh : BLEND * fresh + (1 - BLEND) * countedDown;
    this.last = { id: job.id, elapsed: job.elapsedSeconds, eta };
    return { ...job, etaSeconds: eta };
  }
}

/** `client` whose job snapshots carry a smoothed time left. */
export function withSteadyEta<C extends JobsApi>(client: C, smoother = new EtaSmoother()): JobsApi {
  return {
    job: async (id) => smoother.smooth(await client.job(id)),
    cancel: (id) => client.cancel(id),
  };
}
