import type { SolveReport } from './api/sessionMessages';
import type { StreamlinesResult } from './api/types';
import type { JetfieldScene, Particle } from './model/generated/scene';
import type { OverlayStats } from './view/fieldOverlay';

/** What the last `done` of the live session said. */
export interface DoneInfo {
  revision: number;
  elapsedMs: number;
  dropped: number;
  lines: number;
}

/** The last `solve` message of the live session (the solved particles and the report). */
export interface SolveInfo {
  revision: number;
  report: SolveReport;
  particles: Particle[];
}

/** Read-only probes for the browser tests (window.__jetfield). */
export interface JetfieldTestHook {
  readonly scene: JetfieldScene;
  /** Revision of the document (increases on every change, drag previews included). */
  readonly revision: number;
  /** The lines, warnings and solve report of the last finished revision. */
  readonly lastResult: StreamlinesResult | null;
  readonly lastSolve: SolveInfo | null;
  /** Revision whose lines are on screen (-1 before any). */
  readonly shownRevision: number;
  readonly lastDone: DoneInfo | null;
  /** Session messages ignored because they carried an older revision. */
  readonly ignoredMessages: number;
  readonly tool: string;
  readonly selection: { particles: readonly string[]; elements: readonly string[] };
  readonly undoCount: number;
  readonly redoCount: number;
  /**
   * Client (page) coordinates of a world point (z = 0 when left out), for clicking at exact
   * positions.
   */
  worldToClient(x: number, y: number, z?: number): [number, number];
  /** Arrow glyphs and tracers drawn from the browser's evaluator of the solved field. */
  readonly field: OverlayStats;
  /** Arrow k as [x, y, z, ux, uy, uz], or null when arrows are off. */
  arrow(k: number): number[] | null;
  /** Tracer positions, (count, dim) flattened ([] when off). */
  tracerPositions(): number[];
  readonly snap: { enabled: boolean; step: number };
}

declare global {
  interface Window {
    __jetfield?: JetfieldTestHook;
  }
}

export function installTestHook(hook: JetfieldTestHook): void {
  window.__jetfield = hook;
}
