/**
 * Decoder of the session's binary streamline batches (layout: shared/schema/session-binary.md).
 * Little-endian header of 24 bytes + 4 per line, then Float32 positions and speeds.
 */
import type { Polyline } from './types';

export const BATCH_MAGIC = 'JFSB';
export const BATCH_VERSION = 1;
export const BATCH_HEADER_BYTES = 24;

export type BatchPass = 'coarse' | 'full';
const PASSES: readonly BatchPass[] = ['coarse', 'full'];

export interface DecodedBatch {
  version: number;
  dim: 2 | 3;
  pass: BatchPass;
  revision: number;
  /** Index of the batch within its revision (both passes). */
  batch: number;
  /** Index of this batch's first line within its pass. */
  firstLine: number;
  lines: Polyline[];
}

/** A frame that does not follow the layout. */
export class BatchFormatError extends Error {
  constructor(message: string) {
    super(`malformed streamline batch: ${message}`);
    this.name = 'BatchFormatError';
  }
}

/** Bytes of a batch with these vertex counts: 24 + 4 L + 4 V (dim + 1). */
export function encodedSize(vertexCounts: readonly number[], dim: number): number {
  const total = vertexCounts.reduce((a, b) => a + b, 0);
  return BATCH_HEADER_BYTES + 4 * vertexCounts.length + 4 * total * (dim + 1);
}

/** Decode one binary frame; throws BatchFormatError on any mismatch with the layout. */
export function decodeBatch(buffer: ArrayBuffer | ArrayBufferView): DecodedBatch {
  const view =
    buffer instanceof ArrayBuffer
      ? new DataView(buffer)
      : new DataView(buffer.buffer, buffer.byteOffset, buffer.byteLength);
  if (view.byteLength < BATCH_HEADER_BYTES) {
    throw new BatchFormatError(`need at least ${BATCH_HEADER_BYTES} bytes, got ${view.byteLength}`);
  }
  const magic = String.fromCharCode(
    view.getUint8(0),
    view.getUint8(1),
    view.getUint8(2),
    view.getUint8(3),
  );
  if (magic !== BATCH_MAGIC)
    throw new BatchFormatError(`magic must be ${BATCH_MAGIC}, got ${JSON.stringify(magic)}`);
  const version = view.getUint16(4, true);
  if (version !== BATCH_VERSION) throw new BatchFormatError(`unsupported version ${version}`);
  const dim = view.getUint8(6);
  const passCode = view.getUint8(7);
  if ((dim !== 2 && dim !== 3) || passCode >= PASSES.length) {
    throw new BatchFormatError(`bad header: dim ${dim}, pass ${passCode}`);
  }
  const revision = view.getUint32(8, true);
  const batch = view.getUint32(12, true);
  const firstLine = view.getUint32(16, true);
  const lineCount = view.getUint32(20, true);
  if (view.byteLength < BATCH_HEADER_BYTES + 4 * lineCount) {
    throw new BatchFormatError(`${view.byteLength} bytes is too short for ${lineCount} lines`);
  }
  const counts: number[] = [];
  for (let j = 0; j < lineCount; j++) counts.push(view.getUint32(BATCH_HEADER_BYTES + 4 * j, true));
  const expected = encodedSize(counts, dim);
  if (view.byteLength !== expected) {
    throw new BatchFormatError(`${view.byteLength} bytes, the header says ${expected}`);
  }
  const total = counts.reduce((a, b) => a + b, 0);
  let position = BATCH_HEADER_BYTES + 4 * lineCount;
  let speed = position + 4 * total * dim;
  const lines: Polyline[] = counts.map((k) => {
    const points: number[][] = [];
    const speeds: number[] = [];
    for (let v = 0; v < k; v++) {
      const p: number[] = [];
      for (let c = 0; c < dim; c++, position += 4) p.push(view.getFloat32(position, true));
      points.push(p);
      speeds.push(view.getFloat32(speed, true));
      speed += 4;
    }
    return { points, speeds };
  });
  return { version, dim, pass: PASSES[passCode], revision, batch, firstLine, lines };
}
