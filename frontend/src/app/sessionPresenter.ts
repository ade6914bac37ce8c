/**
 * What the page shows while the live session answers: every edit of a non-empty scene goes to the
 * session, and its answers arrive as pending, solve, lines (coarse, then full) and done, or an
 * error. Only the newest revision's answers get here (api/session.ts), in that order. The
 * presenter keeps the last of each (the test hook reads them) and puts them on the screen:
 * the status line, the solve report, the speed legend, the streamlines, the browser's field
 * overlay and the solved particles of the generators. An empty scene asks nothing and shows the
 * start hint.
 */
import type { SessionEvents } from '../api/session';
import type { SolveReport } from '../api/sessionMessages';
import type { Polyline, StreamlinesResult } from '../api/types';
import type { EditorDocument, JetfieldScene, Particle } from '../model/document';
import type { Emitter } from '../model/emitter';
import type { SolvedField } from '../view/fieldOverlay';
import { type PacerClock, ReadoutPacer } from '../view/readoutPacer';
import type { StatusKind } from '../view/statusView';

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

/** The part of the session client the presenter drives (api/session.ts SessionClient). */
export interface SessionLike {
  readonly events: Emitter<SessionEvents>;
  send(scene: JetfieldScene, revision: number, options: { interactive: boolean }): void;
  skip(revision: number): void;
}

/** Where the answers are shown (the page's views; recorders in tests). */
export interface SessionScreen {
  readonly status: { readonly kind: StatusKind; show(kind: StatusKind, text: string): void };
  readonly report: { show(report: SolveReport): void; clear(): void };
  readonly legend: { set(lines: readonly Polyline[]): void };
  /** The viewport's streamlines. */
  readonly lines: {
    setStreamlines(lines: readonly Polyline[]): unknown;
    /** A finished set: simplify it, when idle, for the next gesture's first frame. */
    prepareGestureDetail(): void;
  };
  /** The arrows and tracers drawn from the solved field (view/fieldOverlay.ts). */
  readonly field: { setSolved(solved: SolvedField | null): void };
  /** The particles the scene's elements generated, as solved (drawn, picked, framed). */
  showGenerated(particles: Particle[]): void;
}

export interface PresenterOptions {
  /** The readout pacers' clock (the page's by default). */
  readonly pacerClock?: PacerClock;
}

/** The status line of an empty scene: where to click, and where the shortcuts are. */
export function startHint(scene: JetfieldScene): string {
  const { min, max } = scene.bounds;
  const box = min.map((lo, i) => `${'xyz'[i]} ${lo}…${max[i]}`).join(', ');
  return (
    `Click inside the box (${box}) to place a particle, or add a generator. ` +
    '? lists the shortcuts.'
  );
}

/** The status line of a finished set: the line count and the solve's warnings. */
export function describeResult(result: StreamlinesResult): string {
  const base = `${result.lines.length} streamlines`;
  return result.warnings.length ? `${base} — ${result.warnings.join('; ')}` : base;
}

const isEmpty = (scene: JetfieldScene) =>
  scene.particles.length === 0 && scene.elements.length === 0;

export class SessionPresenter {
  private result: StreamlinesResult | null = null;
  private solve: SolveInfo | null = null;
  private done: DoneInfo | null = null;
  private shown = -1;
  /** The report of the revision being traced (null until its solve arrives). */
  private solveReport: SolveReport | null = null;
  // during a drag the readouts show the newest numbers a few times a second (readoutPacer.ts)
  private readonly reportPacer: ReadoutPacer;
  private readonly legendPacer: ReadoutPacer;

  constructor(
    private readonly doc: EditorDocument,
    private readonly session: SessionLike,
    private readonly screen: SessionScreen,
    options: PresenterOptions = {},
  ) {
    this.reportPacer = new ReadoutPacer(undefined, options.pacerClock);
    this.legendPacer = new ReadoutPacer(undefined, options.pacerClock);
    doc.events.on('changed', ({ scene, revision, gestureStep }) => {
      if (isEmpty(scene)) this.showEmpty(scene, revision);
      // a drag or slider step: the server shows its coarse pass and keeps its cores for the next
      else session.send(scene, revision, { interactive: gestureStep });
    });
    const events = session.events;
    events.on('pending', () => this.onPending());
    events.on('solve', ({ revision, message }) => this.onSolve(revision, message));
    events.on('lines', ({ revision, pass, lines }) => this.onLines(revision, pass, lines));
    events.on('done', ({ revision, message, lines }) => this.onDone(revision, message, lines));
    events.on('error', ({ revision, error }) => this.onError(revision, error.describe()));
  }

  /** The lines, warnings and solve report of the last finished revision. */
  get lastResult(): StreamlinesResult | null {
    return this.result;
  }

  get lastSolve(): SolveInfo | null {
    return this.solve;
  }

  get lastDone(): DoneInfo | null {
    return this.done;
  }

  /** Revision whose lines are on screen (-1 before any). */
  get shownRevision(): number {
    return this.shown;
  }

  /** The hint of the document's scene, when it is empty (at start, before any edit). */
  showStartHint(): void {
    this.screen.status.show('idle', startHint(this.doc.scene));
  }

  private showEmpty(scene: JetfieldScene, revision: number): void {
    this.session.skip(revision);
    this.result = null;
    this.shown = revision;
    this.screen.showGenerated([]);
    this.screen.lines.setStreamlines([]);
    this.screen.field.setSolved(null);
    this.clearReadouts();
    this.screen.status.show('idle', startHint(scene));
  }

  private onPending(): void {
    this.solveReport = null;
    // already tracing (a drag sends a revision per frame): keep the progress line, no flicker
    if (this.screen.status.kind !== 'busy') this.screen.status.show('busy', 'Tracing streamlines…');
  }

  private onSolve(revision: number, message: SessionEvents['solve']['message']): void {
    const particles = message.particles as Particle[];
    this.solveReport = message.report;
    this.solve = { revision, report: message.report, particles };
    const report = this.screen.report;
    this.reportPacer.write(() => report.show(message.report), this.doc.gestureInProgress);
    this.screen.showGenerated(particles);
    // only the newest revision's solve gets here, so the document's kernel and box are its own
    const { dim, kernel, bounds } = this.doc.scene;
    this.screen.field.setSolved({ particles, dim, a: kernel.a, bounds });
  }

  private onLines(revision: number, pass: SessionEvents['lines']['pass'], lines: Polyline[]) {
    this.shown = revision;
    this.screen.lines.setStreamlines(lines);
    this.showLegend(lines);
    const preview = pass === 'coarse' ? 'preview ' : '';
    this.screen.status.show('busy', `Tracing streamlines… ${lines.length} ${preview}lines so far`);
  }

  private onDone(
    revision: number,
    message: SessionEvents['done']['message'],
    lines: Polyline[],
  ): void {
    const report = this.solveReport;
    const solve = report && report.constrained > 0 ? report : null;
    this.result = { lines, warnings: report?.warnings ?? [], solve };
    const { elapsedMs, dropped } = message;
    this.done = { revision, elapsedMs, dropped, lines: message.lines };
    this.shown = revision;
    this.screen.lines.setStreamlines(lines);
    this.screen.lines.prepareGestureDetail();
    this.showLegend(lines);
    this.screen.status.show('ready', describeResult(this.result));
  }

  private onError(revision: number | null, message: string): void {
    this.result = null;
    this.shown = revision ?? this.shown;
    this.screen.lines.setStreamlines([]);
    this.screen.field.setSolved(null);
    this.clearReadouts();
    this.screen.status.show('error', message);
  }

  private showLegend(lines: readonly Polyline[]): void {
    const legend = this.screen.legend;
    this.legendPacer.write(() => legend.set(lines), this.doc.gestureInProgress);
  }

  private clearReadouts(): void {
    this.reportPacer.cancel();
    this.legendPacer.cancel();
    this.screen.legend.set([]);
    this.screen.report.clear();
  }
}
