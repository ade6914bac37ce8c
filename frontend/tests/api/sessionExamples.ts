/** The shared session examples (shared/schema/examples/session), read from disk for the tests. */
import { readdirSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

export const SCHEMA_DIR = fileURLToPath(new URL('../../../shared/schema/', import.meta.url));
export const EXAMPLES_DIR = `${SCHEMA_DIR}examples/session/`;

export function readJson<T = unknown>(path: string): T {
  return JSON.parse(readFileSync(path, 'utf8')) as T;
}

/** An ArrayBuffer holding exactly the file's bytes (byteOffset 0, as a WebSocket delivers it). */
export function readBuffer(path: string): ArrayBuffer {
  const bytes = readFileSync(path);
  const copy = new ArrayBuffer(bytes.byteLength);
  new Uint8Array(copy).set(bytes);
  return copy;
}

export function exampleNames(dir: string, suffix: string): string[] {
  return readdirSync(dir)
    .filter((name) => name.endsWith(suffix))
    .sort();
}

export interface BatchDescription {
  version: number;
  dim: 2 | 3;
  pass: 'coarse' | 'full';
  revision: number;
  batch: number;
  firstLine: number;
  byteLength: number;
  lines: Array<{ points: number[][]; speeds: number[] }>;
}

/** Names of the JSON message examples (not the .json descriptions of .bin files). */
export function messageExampleNames(): string[] {
  const bins = new Set(exampleNames(EXAMPLES_DIR, '.bin').map((n) => n.replace(/\.bin$/, '')));
  return exampleNames(EXAMPLES_DIR, '.json').filter((n) => !bins.has(n.replace(/\.json$/, '')));
}
