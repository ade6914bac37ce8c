import { describe, expect, it } from 'vitest';
import { decodeBatch, type DecodedBatch } from '../../src/api/binaryBatch';
import { RevisionFilter, type Incoming } from '../../src/api/revisionFilter';
import type { ServerMessage } from '../../src/api/sessionMessages';
import { EXAMPLES_DIR, readBuffer, readJson } from './sessionExamples';

// the shared examples: solve, a full batch and done of revision 7, a coarse 3D batch of revision 9
const solve = readJson<ServerMessage>(EXAMPLES_DIR + 'solve.json');
const done = readJson<ServerMessage>(EXAMPLES_DIR + 'done.json');
const error8 = readJson<ServerMessage>(EXAMPLES_DIR + 'error.json');
const anonymous = readJson<ServerMessage>(EXAMPLES_DIR + 'error_without_revision.json');
const full7 = decodeBatch(readBuffer(EXAMPLES_DIR + 'batch_2d.bin'));
const coarse9 = decodeBatch(readBuffer(EXAMPLES_DIR + 'batch_3d_coarse.bin'));

const json = (message: ServerMessage): Incoming => ({ kind: 'json', message });
const batch = (b: DecodedBatch): Incoming => ({ kind: 'batch', batch: b });
const retag = (b: DecodedBatch, revision: number, pass = b.pass): DecodedBatch => ({
  ...b,
  revision,
  pass,
});

describe('RevisionFilter', () => {
  it('passes the messages of the newest revision through, in order', () => {
    const filter = new RevisionFilter();
    filter.begin(7);
    expect(filter.accept(json(solve))?.type).toBe('solve');
    expect(filter.accept(batch(full7))).toEqual({
      type: 'lines',
      revision: 7,
      pass: 'full',
      lines: full7.lines,
    });
    const end = filter.accept(json(done));
    expect(end).toEqual({ type: 'done', revision: 7, message: done, lines: full7.lines });
    expect(filter.pending).toBe(false);
    expect(filter.ignored).toBe(0);
  });

  it('ignores everything tagged with an older revision, JSON and binary', () => {
    const filter = new RevisionFilter();
    filter.begin(7);
    filter.begin(8);
    expect(filter.accept(json(solve))).toBeNull();
    expect(filter.accept(batch(full7))).toBeNull();
    expect(filter.accept(json(done))).toBeNull();
    expect(filter.ignored).toBe(3);
    expect(filter.pending).toBe(true);
    // the error of revision 8 is the newest's: it ends revision 8
    expect(filter.accept(json(error8))).toEqual({ type: 'error', revision: 8, message: error8 });
    expect(filter.pending).toBe(false);
  });

  it('reports an error without a revision whatever the newest is', () => {
    const filter = new RevisionFilter();
    filter.begin(12);
    expect(filter.accept(json(anonymous))).toEqual({
      type: 'error',
      revision: null,
      message: anonymous,
    });
  });

  it('shows the coarse pass until the full set starts, then only full lines', () => {
    const filter = new RevisionFilter();
    filter.begin(9);
    const first = filter.accept(batch(coarse9));
    expect(first).toMatchObject({ pass: 'coarse', lines: coarse9.lines });
    const fullA = retag(full7, 9, 'full');
    const fullB = { ...fullA, batch: 2, firstLine: fullA.lines.length };
    expect(filter.accept(batch(fullA))).toMatchObject({ pass: 'full', lines: fullA.lines });
    const both = filter.accept(batch(fullB));
    expect(both).toMatchObject({ pass: 'full', lines: [...fullA.lines, ...fullB.lines] });
    // a coarse batch after the full set began is stale
    expect(filter.accept(batch(coarse9))).toBeNull();
  });

  it('ignores what arrives after the revision ended, and refuses revisions that do not ' +
      'increase', () => {
    const filter = new RevisionFilter();
    filter.begin(7);
    filter.accept(json(done));
    expect(filter.accept(batch(full7))).toBeNull();
    expect(() => filter.begin(7)).toThrow(RangeError);
    filter.begin(10, false);
    expect(filter.pending).toBe(false);
    expect(filter.accept(batch(retag(full7, 10)))).toBeNull();
  });
});
