/**
 * Read the numeric arrays of an NPZ archive (a zip of .npy files, stored or deflated) in plain
 * TypeScript: the editor reads a frame's density itself for the live backdrop. Deflated members
 * are inflated by the `inflateRaw` the caller gives (the browser's DecompressionStream, Node's
 * zlib in tests). Arrays of other kinds than numbers (the 'sampling' string) are left out.
 */

export interface NpyArray {
  readonly shape: readonly number[];
  /** The values in C order (the last axis fastest), as float64. */
  readonly data: Float64Array;
}

export type InflateRaw = (bytes: Uint8Array) => Promise<Uint8Array>;

/** Most bytes one member may inflate to (the server's own upload limit). */
export const MAX_MEMBER_BYTES = 256 * 1024 * 1024;

interface Member {
  readonly name: string;
  readonly method: number;
  readonly compressedSize: number;
  readonly size: number;
  readonly localOffset: number;
}

export class NpzError extends Error {}

/** The numeric arrays of `bytes`, by name (without the .npy suffix). */
export async function readNpz(
  bytes: Uint8Array,
  inflateRaw: InflateRaw,
): Promise<Map<string, NpyArray>> {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const arrays = new Map<string, NpyArray>();
  for (const member of centralDirectory(view)) {
    if (!member.name.endsWith('.npy')) continue;
    if (member.size > MAX_MEMBER_BYTES)
      throw new NpzError(`${member.name}: ${member.size} bytes is past the limit`);
    const raw = await memberBytes(bytes, view, member, inflateRaw);
    const array = parseNpy(raw, member.name);
    if (array) arrays.set(member.name.slice(0, -4), array);
  }
  return arrays;
}

function centralDirectory(view: DataView): Member[] {
  const end = findEnd(view);
  let count = view.getUint16(end + 10, true);
  let offset = view.getUint32(end + 16, true);
  if (count === 0xffff || offset === 0xffffffff) {
    // ZIP64: the locator just before the end record points at the ZIP64 end record
    const locator = end - 20;
    if (locator < 0 || view.getUint32(locator, true) !== 0x07064b50)
      throw new NpzError('a ZIP64 archive without its locator');
    const end64 = Number(view.getBigUint64(locator + 8, true));
    count = Number(view.getBigUint64(end64 + 32, true));
    offset = Number(view.getBigUint64(end64 + 48, true));
  }
  const members: Member[] = [];
  for (let m = 0; m < count; m++) {
    if (offset + 46 > view.byteLength || view.getUint32(offset, true) !== 0x02014b50)
      throw new NpzError('a damaged zip directory');
    const nameLength = view.getUint16(offset + 28, true);
    const extraLength = view.getUint16(offset + 30, true);
    const commentLength = view.getUint16(offset + 32, true);
    const name = ascii(view, offset + 46, nameLength);
    let compressedSize = view.getUint32(offset + 20, true);
    let size = view.getUint32(offset + 24, true);
    let localOffset = view.getUint32(offset + 42, true);
    // ZIP64 extra field: the 0xffffffff values follow in this order
    let extra = offset + 46 + nameLength;
    const extraEnd = extra + extraLength;
    while (extra + 4 <= extraEnd) {
      const id = view.getUint16(extra, true);
      const length = view.getUint16(extra + 2, true);
      if (id === 0x0001) {
        let at = extra + 4;
        const next = () => {
          const value = Number(view.getBigUint64(at, true));
          at += 8;
          return value;
        };
        if (size === 0xffffffff) size = next();
        if (compressedSize === 0xffffffff) compressedSize = next();
        if (localOffset === 0xffffffff) localOffset = next();
      }
      extra += 4 + length;
    }
    members.push({
      name,
      method: view.getUint16(offset + 10, true),
      compressedSize,
      size,
      localOffset,
    });
    offset = extraEnd + commentLength;
  }
  return members;
}

function findEnd(view: DataView): number {
  const last = view.byteLength - 22;
  for (let at = last; at >= Math.max(0, last - 65557); at--) {
    if (view.getUint32(at, true) === 0x06054b50) return at;
  }
  throw new NpzError('not a zip archive (no end of central directory)');
}

async function memberBytes(
  bytes: Uint8Array,
  view: DataView,
  member: Member,
  inflateRaw: InflateRaw,
): Promise<Uint8Array> {
  const at = member.localOffset;
  if (at + 30 > view.byteLength || view.getUint32(at, true) !== 0x04034b50)
    throw new NpzError(`${member.name}: a damaged zip entry`);
  const start = at + 30 + view.getUint16(at + 26, true) + view.getUint16(at + 28, true);
  const data = bytes.subarray(start, start + member.compressedSize);
  if (data.length !== member.compressedSize) throw new NpzError(`${member.name}: cut short`);
  if (member.method === 0) return data;
  if (member.method !== 8)
    throw new NpzError(`${member.name}: zip compression ${member.method} is not supported`);
  const inflated = await inflateRaw(data);
  if (inflated.length !== member.size)
    throw new NpzError(`${member.name}: inflated to ${inflated.length} bytes, not ${member.size}`);
  return inflated;
}

function ascii(view: DataView, at: number, length: number): string {
  let text = '';
  for (let k = 0; k < length; k++) text += String.fromCharCode(view.getUint8(at + k));
  return text;
}

const READERS: Record<string, [number, (v: DataView, at: number, little: boolean) => number]> = {
  f4: [4, (v, at, le) => v.getFloat32(at, le)],
  f8: [8, (v, at, le) => v.getFloat64(at, le)],
  i1: [1, (v, at) => v.getInt8(at)],
  u1: [1, (v, at) => v.getUint8(at)],
  b1: [1, (v, at) => v.getUint8(at)],
  i2: [2, (v, at, le) => v.getInt16(at, le)],
  u2: [2, (v, at, le) => v.getUint16(at, le)],
  i4: [4, (v, at, le) => v.getInt32(at, le)],
  u4: [4, (v, at, le) => v.getUint32(at, le)],
  i8: [8, (v, at, le) => Number(v.getBigInt64(at, le))],
  u8: [8, (v, at, le) => Number(v.getBigUint64(at, le))],
};

/** One .npy file: numbers only (null for strings and objects). */
export function parseNpy(bytes: Uint8Array, name = 'array'): NpyArray | null {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (bytes.length < 10 || view.getUint8(0) !== 0x93 || ascii(view, 1, 5) !== 'NUMPY')
    throw new NpzError(`${name}: not a .npy file`);
  const major = view.getUint8(6);
  const headerLength = major === 1 ? view.getUint16(8, true) : view.getUint32(8, true);
  const headerStart = major === 1 ? 10 : 12;
  const header = ascii(view, headerStart, headerLength);
  const descr = /'descr':\s*'([<>|=])([a-zA-Z]\d+)'/.exec(header);
  const fortran = /'fortran_order':\s*(True|False)/.exec(header);
  const shapeText = /'shape':\s*\(([^)]*)\)/.exec(header);
  if (!shapeText || !fortran) throw new NpzError(`${name}: an unreadable .npy header`);
  if (!descr) return null;
  const reader = READERS[descr[2]];
  if (!reader) return null;
  const shape = shapeText[1]
    .split(',')
    .map((s) => s.trim())
    .filter((s) => s !== '')
    .map(Number);
  const count = shape.reduce((n, s) => n * s, 1);
  const [size, read] = reader;
  const start = headerStart + headerLength;
  if (start + count * size > bytes.length)
    throw new NpzError(`${name}: ${count} values of shape (${shape}) do not fit in the file`);
  const little = descr[1] !== '>';
  const values = new Float64Array(count);
  for (let k = 0; k < count; k++) values[k] = read(view, start + k * size, little);
  if (fortran[1] === 'False' || shape.length < 2) return { shape, data: values };
  return { shape, data: fortranToC(values, shape) };
}

/** Reorder values stored first axis fastest into C order. */
function fortranToC(values: Float64Array, shape: readonly number[]): Float64Array {
  const out = new Float64Array(values.length);
  const d = shape.length;
  const index = new Array<number>(d).fill(0);
  for (let c = 0; c < values.length; c++) {
    let f = 0;
    let stride = 1;
    for (let a = 0; a < d; a++) {
      f += index[a] * stride;
      stride *= shape[a];
    }
    out[c] = values[f];
    for (let a = d - 1; a >= 0; a--) {
      if (++index[a] < shape[a]) break;
      index[a] = 0;
    }
  }
  return out;
}
