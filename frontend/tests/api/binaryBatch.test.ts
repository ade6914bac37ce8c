import { describe, expect, it } from 'vitest';
import { BatchFormatError, decodeBatch, encodedSize } from '../../src/api/binaryBatch';
import {
  type BatchDescription,
  EXAMPLES_DIR,
  exampleNames,
  readBuffer,
  readJson,
} from './sessionExamples';

const BINS = exampleNames(EXAMPLES_DIR, '.bin');

describe('decodeBatch against the shared examples', () => {
  it('has examples in both dimensions and both passes', () => {
    const described = BINS.map((n) =>
      readJson<BatchDescription>(EXAMPLES_DIR + n.replace(/\.bin$/, '.json')),
    );
    expect(new Set(described.map((d) => d.dim))).toEqual(new Set([2, 3]));
    expect(new Set(described.map((d) => d.pass))).toEqual(new Set(['coarse', 'full']));
  });

  it.each(BINS)('%s decodes to its description', (name) => {
    const buffer = readBuffer(EXAMPLES_DIR + name);
    const want = readJson<BatchDescription>(EXAMPLES_DIR + name.replace(/\.bin$/, '.json'));
    expect(buffer.byteLength).toBe(want.byteLength);
    const batch = decodeBatch(buffer);
    // the examples hold float32-exact numbers, so decoding is exact
    expect(batch).toEqual({
      version: want.version,
      dim: want.dim,
      pass: want.pass,
      revision: want.revision,
      batch: want.batch,
      firstLine: want.firstLine,
      lines: want.lines,
    });
    expect(
      encodedSize(
        want.lines.map((l) => l.points.length),
        want.dim,
      ),
    ).toBe(buffer.byteLength);
  });

  it('decodes a view into a larger buffer (non-zero byteOffset)', () => {
    const bytes = new Uint8Array(readBuffer(EXAMPLES_DIR + 'batch_2d.bin'));
    const padded = new Uint8Array(bytes.length + 8);
    padded.set(bytes, 4);
    expect(decodeBatch(padded.subarray(4, 4 + bytes.length))).toEqual(decodeBatch(bytes.buffer));
  });
});

describe('decodeBatch refuses frames that break the layout', () => {
  const good = () => new Uint8Array(readBuffer(EXAMPLES_DIR + 'batch_2d.bin'));
  const cases: Array<[string, (b: Uint8Array) => Uint8Array, RegExp]> = [
    ['one float short', (b) => b.slice(0, -4), /the header says/],
    ['one float too many', (b) => Uint8Array.from([...b, 0, 0, 0, 0]), /the header says/],
    ['wrong magic', (b) => Uint8Array.from([88, ...b.slice(1)]), /magic must be JFSB/],
    [
      'version 2',
      (b) => {
        const c = b.slice();
        c[4] = 2;
        return c;
      },
      /unsupported version 2/,
    ],
    [
      'dim 4',
      (b) => {
        const c = b.slice();
        c[6] = 4;
        return c;
      },
      /bad header: dim 4/,
    ],
    [
      'pass 5',
      (b) => {
        const c = b.slice();
        c[7] = 5;
        return c;
      },
      /pass 5/,
    ],
    ['shorter than a header', (b) => b.slice(0, 12), /at least 24 bytes/],
  ];
  it.each(cases)('%s', (_, mutate, message) => {
    expect(() => decodeBatch(mutate(good()))).toThrow(BatchFormatError);
    expect(() => decodeBatch(mutate(good()))).toThrow(message);
  });
});
