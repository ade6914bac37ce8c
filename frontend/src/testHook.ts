/**
 * Read-only probes for the browser tests (window.__jetfield, e2e/): the page's state as numbers
 * and plain data, read through getters so every read is current.
 */
import type { SessionClient } from './api/session';
import type { StreamlinesResult } from './api/types';
import type { DoneInfo, SessionPresenter, SolveInfo } from './app/sessionPresenter';
import type { SmokePreview, SmokeState } from './app/smokePreview';
import type { EditorController } from './interaction/editorController';
import type { SnapSettings } from './interaction/snapping';
import type { EditorDocument, JetfieldScene } from './model/document';
import type { History } from './model/history';
import type { FieldOverlay, OverlayStats } from './view/fieldOverlay';
import type { Viewport } from './view/viewport';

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
  /** The 2D smoke preview: on, playing, steps, total mass and centroid of the density. */
  readonly smoke: SmokeState;
}

declare global {
  interface Window {
    __jetfield?: JetfieldTestHook;
  }
}

/** The parts of the page the probes read. */
export interface ProbedParts {
  readonly doc: EditorDocument;
  readonly history: History;
  readonly session: SessionClient;
  readonly presenter: SessionPresenter;
  readonly controller: EditorController;
  readonly viewport: Viewport;
  readonly overlay: FieldOverlay;
  readonly snap: SnapSettings;
  readonly smoke: SmokePreview;
}

export function installTestHook(parts: ProbedParts): void {
  const { doc, history, session, presenter, controller, viewport, overlay, snap, smoke } = parts;
  window.__jetfield = {
    get scene() {
      return doc.scene;
    },
    get revision() {
      return doc.revision;
    },
    get lastResult() {
      return presenter.lastResult;
    },
    get lastSolve() {
      return presenter.lastSolve;
    },
    get shownRevision() {
      return presenter.shownRevision;
    },
    get lastDone() {
      return presenter.lastDone;
    },
    get ignoredMessages() {
      return session.ignored;
    },
    get tool() {
      return controller.tool;
    },
    get selection() {
      return doc.selection;
    },
    get undoCount() {
      return history.undoCount;
    },
    get redoCount() {
      return history.redoCount;
    },
    worldToClient: (x, y, z) => viewport.worldToClient(z === undefined ? [x, y] : [x, y, z]),
    get field() {
      return overlay.stats;
    },
    arrow: (k) => overlay.arrow(k),
    tracerPositions: () => overlay.tracerPositions(),
    get snap() {
      return { enabled: snap.enabled, step: snap.step };
    },
    get smoke() {
      return smoke.state;
    },
  };
}
