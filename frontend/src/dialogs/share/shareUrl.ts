/**
 * The scene-in-the-URL codec of shared/schema/share-url.md, version 1:
 * `<origin>/#s=1.<base64url(deflate-raw(JSON.stringify(scene)))>` without padding, at most
 * 8000 payload characters, inflated JSON at most 1,000,000 bytes. Decoding reports the first
 * failing step with the spec's message and never throws.
 */
import type { JetfieldScene } from '../../model/generated/scene';
import { checkSceneDocument } from '../files/sceneFile';

export const SHARE_LINK_FORMAT = 1;
export const SHARE_LINK_PREFIX = `${SHARE_LINK_FORMAT}.`;
/** Longest payload (everything after `s=`). */
export const MAX_PAYLOAD_CHARS = 8000;
/** Largest inflated JSON a decoder accepts. */
export const MAX_INFLATED_BYTES = 1_000_000;
export const SCENE_PARAM = 's';

export type LinkResult =
  | { readonly ok: true; readonly url: string; readonly payloadLength: number }
  | { readonly ok: false; readonly message: string };

export type DecodeResult =
  | { readonly ok: true; readonly scene: JetfieldScene }
  | { readonly ok: false; readonly message: string };

export const MESSAGES = {
  noScene: 'This link holds no scene.',
  notBase64: 'This link is damaged (not base64url).',
  cannotDecompress: 'This link is damaged (cannot decompress).',
  inflatedTooLarge: 'This link is damaged (too large).',
  notScene: 'This link is damaged (not a scene document).',
} as const;

export function newerFormatMessage(format: number | string): string {
  return (
    `This link was made by a newer Jetfield (link format ${format}); this one reads format ` +
    `${SHARE_LINK_FORMAT}.`
  );
}

export function tooLargeMessage(length: number): string {
  return (
    `This scene is too large for a link (${length} characters, the limit is ` +
    `${MAX_PAYLOAD_CHARS}). ` +
    'Save it to the library and share the /p/… link, or export a .jetfield.json file.'
  );
}

function base64url(bytes: Uint8Array): string {
  let binary = '';
  for (let i = 0; i < bytes.length; i += 0x8000)
    binary += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(binary).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

function fromBase64url(text: string): Uint8Array | null {
  if (!/^[A-Za-z0-9_-]*$/.test(text) || text.length % 4 === 1) return null;
  const binary = atob(text.replace(/-/g, '+').replace(/_/g, '/'));
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i += 1) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

/**
 * Push `bytes` through a (de)compression stream; 'too-large' once the output passes `limit` bytes.
 */
async function transform(
  bytes: Uint8Array,
  stream: CompressionStream | DecompressionStream,
  limit: number,
): Promise<Uint8Array | 'too-large'> {
  const source = new ReadableStream<Uint8Array>({
    start(controller) {
      controller.enqueue(bytes);
      controller.close();
    },
  });
  const reader = source
    .pipeThrough(stream as unknown as ReadableWritablePair<Uint8Array, Uint8Array>)
    .getReader();
  const chunks: Uint8Array[] = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    total += value.length;
    if (total > limit) {
      await reader.cancel().catch(() => undefined);
      return 'too-large';
    }
    chunks.push(value);
  }
  const out = new Uint8Array(total);
  let offset = 0;
  for (const chunk of chunks) {
    out.set(chunk, offset);
    offset += chunk.length;
  }
  return out;
}

async function deflateRaw(bytes: Uint8Array): Promise<Uint8Array> {
  const out = await transform(
    bytes,
    new CompressionStream('deflate-raw'),
    Number.POSITIVE_INFINITY,
  );
  return out as Uint8Array;
}

/** Inflate, stopping past `limit` bytes: null when the stream is corrupt. */
async function inflateRaw(
  bytes: Uint8Array,
  limit: number,
): Promise<Uint8Array | null | 'too-large'> {
  try {
    return await transform(bytes, new DecompressionStream('deflate-raw'), limit);
  } catch {
    return null;
  }
}

/** The payload for `scene` (`1.<data>`), whatever its length. */
export async function encodeScenePayload(scene: JetfieldScene): Promise<string> {
  const json = new TextEncoder().encode(JSON.stringify(scene));
  return SHARE_LINK_PREFIX + base64url(await deflateRaw(json));
}

/** The link `<base>#s=<payload>`, or the spec's refusal when the payload is over the limit. */
export async function sceneLink(scene: JetfieldScene, base: string): Promise<LinkResult> {
  const payload = await encodeScenePayload(scene);
  if (payload.length > MAX_PAYLOAD_CHARS)
    return { ok: false, message: tooLargeMessage(payload.length) };
  const root = base.split('#')[0];
  return { ok: true, url: `${root}#${SCENE_PARAM}=${payload}`, payloadLength: payload.length };
}

/** The `s=` payload of a URL fragment (`#s=1.xx&v=2`, with or without `#`), or null. */
export function payloadFromHash(hash: string): string | null {
  const fragment = hash.startsWith('#') ? hash.slice(1) : hash;
  for (const part of fragment.split('&')) {
    const eq = part.indexOf('=');
    if (eq > 0 && part.slice(0, eq) === SCENE_PARAM) return part.slice(eq + 1);
  }
  return null;
}

/** Decode a payload step by step (prefix, version, base64url, inflate, JSON, scene checks). */
export async function decodeScenePayload(payload: string | null): Promise<DecodeResult> {
  const match = payload === null ? null : /^(\d+)\.(.*)$/s.exec(payload);
  if (payload === null || match === null) return { ok: false, message: MESSAGES.noScene };
  if (match[1] !== String(SHARE_LINK_FORMAT))
    return { ok: false, message: newerFormatMessage(match[1]) };
  if (payload.length > MAX_PAYLOAD_CHARS)
    return { ok: false, message: tooLargeMessage(payload.length) };
  const bytes = fromBase64url(match[2]);
  if (bytes === null) return { ok: false, message: MESSAGES.notBase64 };
  const inflated = await inflateRaw(bytes, MAX_INFLATED_BYTES);
  if (inflated === null) return { ok: false, message: MESSAGES.cannotDecompress };
  if (inflated === 'too-large') return { ok: false, message: MESSAGES.inflatedTooLarge };
  let value: unknown;
  try {
    value = JSON.parse(new TextDecoder('utf-8', { fatal: true }).decode(inflated));
  } catch {
    return { ok: false, message: MESSAGES.notScene };
  }
  if (typeof value !== 'object' || value === null || Array.isArray(value))
    return { ok: false, message: MESSAGES.notScene };
  const checked = checkSceneDocument(value);
  return checked.ok
    ? checked
    : { ok: false, message: `This link's scene was not opened: ${checked.message}` };
}

/** Absolute URL of a server path (`/p/<id>`) on `origin`. */
export function absoluteUrl(origin: string, path: string): string {
  return new URL(path, origin).toString();
}
