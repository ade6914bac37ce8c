// @vitest-environment jsdom
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { ApiError } from '../../src/api/errors';
import type { SessionEvents } from '../../src/api/session';
import type { DoneMessage, SolveMessage, SolveReport } from '../../src/api/sessionMessages';
import type { Polyline } from '../../src/api/types';
import {
  describeResult,
  type SessionLike,
  SessionPresenter,
  startHint,
} from '../../src/app/sessionPresenter';
import { AddParticleCommand } from '../../src/model/commands/addParticle';
import { RemoveParticlesCommand } from '../../src/model/commands/removeParticles';
import { EditorDocument, emptyScene, type Particle } from '../../src/model/document';
import { ParticleDrag } from '../../src/model/drag';
import { Emitter } from '../../src/model/emitter';
import { History } from '../../src/model/history';
import type { SolvedField } from '../../src/view/fieldOverlay';
import { SpeedLegend } from '../../src/view/legend';
import { ReportView } from '../../src/view/reportView';
import { StatusView } from '../../src/view/statusView';

/** The session's side: records what is sent and skipped; the tests emit its answers. */
class FakeSession implements SessionLike {
  readonly events = new Emitter<SessionEvents>();
  readonly sent: { revision: number; interactive: boolean }[] = [];
  readonly skipped: number[] = [];

  send(_scene: unknown, revision: number, { interactive }: { interactive: boolean }): void {
    this.sent.push({ revision, interactive });
  }

  skip(revision: number): void {
    this.skipped.push(revision);
  }
}

const PARTICLE: Particle = { position: [0, 0], sigma: 0.5, order: 0, momentum: [1, 0] };
const line = (speed: number): Polyline => ({
  points: [
    [0, 0],
    [1, 0],
  ],
  speeds: [speed, speed],
});

function report(over: Partial<SolveReport> = {}): SolveReport {
  return { particles: 1, constrained: 0, free: 1, warnings: [], maxDivergence: 1e-9, ...over };
}

function solve(revision: number, over: Partial<SolveReport> = {}): SolveMessage {
  const generated = { ...PARTICLE, position: [1, 1], element: 'e1' };
  return { type: 'solve', revision, particles: [PARTICLE, generated], report: report(over) };
}

function done(revision: number, lines: number): DoneMessage {
  const counts = { coarseLines: 1, batches: 2, elapsedMs: 12.5, dropped: 0 };
  return { type: 'done', revision, lines, ...counts };
}

function setup() {
  const doc = new EditorDocument(emptyScene(2));
  const history = new History();
  const session = new FakeSession();
  const root = (tag: string) => document.body.appendChild(document.createElement(tag));
  const status = new StatusView(root('p'));
  const reportRoot = root('section');
  const legendRoot = root('div');
  const drawn: { lines: Polyline[][]; prepared: number; solved: (SolvedField | null)[] } = {
    lines: [],
    prepared: 0,
    solved: [],
  };
  const generated: Particle[][] = [];
  const presenter = new SessionPresenter(
    doc,
    session,
    {
      status,
      report: new ReportView(reportRoot),
      legend: new SpeedLegend(legendRoot),
      lines: {
        setStreamlines: (lines) => drawn.lines.push([...lines]),
        prepareGestureDetail: () => (drawn.prepared += 1),
      },
      field: { setSolved: (solved) => drawn.solved.push(solved) },
      showGenerated: (particles) => generated.push(particles),
    },
    { pacerClock: { ...fakeTimers, now: () => Date.now() } },
  );
  const add = () => {
    const command = new AddParticleCommand(doc, PARTICLE);
    history.execute(command);
    return command.key;
  };
  const state = () => ({ kind: status.kind, text: statusText() });
  const statusText = () => document.querySelector('p')!.textContent;
  return { doc, history, session, presenter, drawn, generated, reportRoot, legendRoot, add, state };
}

// the pacers' timers run on vitest's fake clock
const fakeTimers = {
  setTimeout: (callback: () => void, ms: number) => setTimeout(callback, ms),
  clearTimeout: (handle: unknown) => clearTimeout(handle as ReturnType<typeof setTimeout>),
};

beforeEach(() => vi.useFakeTimers());
afterEach(() => {
  vi.useRealTimers();
  document.body.replaceChildren();
});

describe('SessionPresenter', () => {
  it('sends every edit of a non-empty scene, a drag step as interactive', () => {
    const { doc, session, add } = setup();
    const key = add();
    const drag = ParticleDrag.begin(doc, [key]);
    drag.moveTo([[0.5, 0]]);
    expect(session.sent).toEqual([
      { revision: 1, interactive: false },
      { revision: 2, interactive: true },
    ]);
  });

  it('shows the answers of a revision as they arrive: busy, report, coarse lines, ready', () => {
    const { session, presenter, drawn, generated, reportRoot, legendRoot, add, state } = setup();
    add();
    session.events.emit('pending', { revision: 1 });
    expect(state()).toEqual({ kind: 'busy', text: 'Tracing streamlines…' });

    session.events.emit('solve', { revision: 1, message: solve(1) });
    expect(reportRoot.dataset.maxDivergence).toBe('1e-9');
    // the generated particles go to the drawing; the solved field is the document's
    expect(generated.at(-1)).toHaveLength(2);
    expect(drawn.solved.at(-1)).toMatchObject({ dim: 2, a: 1, bounds: { min: [-3, -3] } });
    expect(presenter.lastSolve?.revision).toBe(1);

    session.events.emit('lines', { revision: 1, pass: 'coarse', lines: [line(2)] });
    expect(state()).toEqual({ kind: 'busy', text: 'Tracing streamlines… 1 preview lines so far' });
    expect(presenter.shownRevision).toBe(1);
    expect(legendRoot.querySelector('.legend-max')?.textContent).toBe('2');
    expect(presenter.lastResult).toBeNull();

    const lines = [line(2), line(4)];
    session.events.emit('done', { revision: 1, message: done(1, 2), lines });
    expect(state()).toEqual({ kind: 'ready', text: '2 streamlines' });
    expect(drawn.lines.at(-1)).toEqual(lines);
    expect(drawn.prepared).toBe(1);
    expect(legendRoot.querySelector('.legend-max')?.textContent).toBe('4');
    expect(presenter.lastResult).toEqual({ lines, warnings: [], solve: null });
    expect(presenter.lastDone).toEqual({ revision: 1, elapsedMs: 12.5, dropped: 0, lines: 2 });
  });

  it("keeps a constrained solve's report and its warnings with the result", () => {
    const { session, presenter, add, state } = setup();
    add();
    const constrained = { constrained: 1, free: 0, warnings: ['sigma is small'] };
    session.events.emit('pending', { revision: 1 });
    session.events.emit('solve', { revision: 1, message: solve(1, constrained) });
    session.events.emit('done', { revision: 1, message: done(1, 1), lines: [line(1)] });
    expect(state()).toEqual({ kind: 'ready', text: '1 streamlines — sigma is small' });
    expect(presenter.lastResult?.solve).toMatchObject({ constrained: 1 });
  });

  it('keeps the progress line while a drag traces revision after revision', () => {
    const { session, add, state } = setup();
    add();
    session.events.emit('pending', { revision: 1 });
    session.events.emit('lines', { revision: 1, pass: 'coarse', lines: [line(1)] });
    session.events.emit('pending', { revision: 2 });
    expect(state()).toEqual({ kind: 'busy', text: 'Tracing streamlines… 1 preview lines so far' });
  });

  it('clears the lines, the field and the readouts on an error and shows its message', () => {
    const { session, presenter, drawn, reportRoot, add, state } = setup();
    add();
    session.events.emit('solve', { revision: 1, message: solve(1) });
    session.events.emit('done', { revision: 1, message: done(1, 1), lines: [line(1)] });
    const error = new ApiError(0, '-1 is not greater than 0', '/scene/particles/0/sigma');
    session.events.emit('error', { revision: 2, error });
    expect(state()).toEqual({
      kind: 'error',
      text: '-1 is not greater than 0 (at /scene/particles/0/sigma)',
    });
    expect(presenter.lastResult).toBeNull();
    expect(presenter.shownRevision).toBe(2);
    expect(drawn.lines.at(-1)).toEqual([]);
    expect(drawn.solved.at(-1)).toBeNull();
    expect(reportRoot.children).toHaveLength(0);
    // an error the server could not tie to a revision leaves the shown revision as it is
    session.events.emit('error', { revision: null, error: new ApiError(0, 'closed') });
    expect(presenter.shownRevision).toBe(2);
  });

  it(
    'asks nothing for an empty scene: skips its revision, clears the picture, shows the ' + 'hint',
    () => {
      const { doc, history, session, presenter, drawn, generated, add, state } = setup();
      const key = add();
      session.events.emit('solve', { revision: 1, message: solve(1) });
      history.execute(new RemoveParticlesCommand(doc, [key]));
      expect(session.skipped).toEqual([2]);
      expect(session.sent.map((s) => s.revision)).toEqual([1]);
      expect(presenter.shownRevision).toBe(2);
      expect(generated.at(-1)).toEqual([]);
      expect(drawn.lines.at(-1)).toEqual([]);
      expect(drawn.solved.at(-1)).toBeNull();
      expect(state()).toEqual({ kind: 'idle', text: startHint(doc.scene) });
    },
  );

  it('paces the readouts during a drag and shows the last ones when the interval is over', () => {
    const { doc, session, reportRoot, add } = setup();
    const key = add();
    session.events.emit('solve', { revision: 1, message: solve(1, { maxDivergence: 1 }) });
    const drag = ParticleDrag.begin(doc, [key]);
    drag.moveTo([[0.5, 0]]);
    session.events.emit('solve', { revision: 2, message: solve(2, { maxDivergence: 2 }) });
    drag.moveTo([[0.6, 0]]);
    session.events.emit('solve', { revision: 3, message: solve(3, { maxDivergence: 3 }) });
    expect(reportRoot.dataset.maxDivergence).toBe('1');
    vi.advanceTimersByTime(200);
    expect(reportRoot.dataset.maxDivergence).toBe('3');
  });

  it('shows the start hint of the open scene', () => {
    const { presenter, state, doc } = setup();
    presenter.showStartHint();
    expect(state()).toEqual({
      kind: 'idle',
      text:
        'Click inside the box (x -3…3, y -3…3) to place a particle, or add a generator. ' +
        '? lists the shortcuts.',
    });
    expect(startHint(doc.scene)).toContain('x -3…3, y -3…3');
  });
});

describe('describeResult', () => {
  it('counts the lines and joins the warnings', () => {
    expect(describeResult({ lines: [line(1)], warnings: [], solve: null })).toBe('1 streamlines');
    expect(describeResult({ lines: [], warnings: ['a', 'b'], solve: null })).toBe(
      '0 streamlines — a; b',
    );
  });
});
