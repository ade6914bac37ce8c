/**
 * Latest wins on the client: keeps only what belongs to the newest revision sent and
 * assembles its lines (coarse pass first, replaced by the full set as it arrives).
 */
import type { DecodedBatch, BatchPass } from './binaryBatch';
import type { DoneMessage, ErrorMessage, ServerMessage, SolveMessage } from './sessionMessages';
import type { Polyline } from './types';

export type Incoming =
  { kind: 'json'; message: ServerMessage } | { kind: 'batch'; batch: DecodedBatch };

export type Update =
  | { type: 'solve'; revision: number; message: SolveMessage }
  /** `lines` is everything to show now for the revision (a fresh array each time). */
  | { type: 'lines'; revision: number; pass: BatchPass; lines: Polyline[] }
  | { type: 'done'; revision: number; message: DoneMessage; lines: Polyline[] }
  | { type: 'error'; revision: number | null; message: ErrorMessage };

export class RevisionFilter {
  private latest = -1;
  private pass: BatchPass | null = null;
  private lines: Polyline[] = [];
  private settled = true;
  /** Messages dropped because they carried an older revision. */
  ignored = 0;

  /** The newest revision sent. */
  get revision(): number {
    return this.latest;
  }

  /** Whether the newest revision still waits for its done or error. */
  get pending(): boolean {
    return !this.settled;
  }

  /** A new revision was sent (or skipped): from now on only its messages count. */
  begin(revision: number, expectAnswer = true): void {
    if (!(revision > this.latest))
      throw new RangeError(`revision must be > ${this.latest}, got ${revision}`);
    this.latest = revision;
    this.pass = null;
    this.lines = [];
    this.settled = !expectAnswer;
  }

  /** Stop waiting for the newest revision (its connection is gone): later messages are ignored. */
  settle(): void {
    this.settled = true;
  }

  /** The update `incoming` makes, or null when it is stale (older revision) or after the end. */
  accept(incoming: Incoming): Update | null {
    const revision = incoming.kind === 'json' ? incoming.message.revision : incoming.batch.revision;
    if (revision === null && incoming.kind === 'json' && incoming.message.type === 'error') {
      this.settled = true;
      return { type: 'error', revision: null, message: incoming.message };
    }
    if (revision !== this.latest || this.settled) {
      this.ignored += 1;
      return null;
    }
    if (incoming.kind === 'batch') return this.addBatch(incoming.batch);
    const message = incoming.message;
    switch (message.type) {
      case 'solve':
        return { type: 'solve', revision, message };
      case 'done':
        this.settled = true;
        return { type: 'done', revision, message, lines: [...this.lines] };
      case 'error':
        this.settled = true;
        return { type: 'error', revision, message };
    }
  }

  private addBatch(batch: DecodedBatch): Update | null {
    if (batch.pass === 'coarse' && this.pass === 'full') {
      this.ignored += 1;
      return null;
    }
    if (batch.pass !== this.pass) {
      this.pass = batch.pass;
      this.lines = [];
    }
    this.lines = [...this.lines, ...batch.lines];
    return { type: 'lines', revision: batch.revision, pass: batch.pass, lines: this.lines };
  }
}
