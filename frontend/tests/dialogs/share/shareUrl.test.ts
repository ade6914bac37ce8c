import { deflateRawSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import {
  decodeScenePayload,
  encodeScenePayload,
  MAX_INFLATED_BYTES,
  MAX_PAYLOAD_CHARS,
  MESSAGES,
  newerFormatMessage,
  payloadFromHash,
  sceneLink,
  tooLargeMessage,
} from '../../../src/dialogs/share/shareUrl';
import { noisyScene, scene3d, VECTOR_SCENE } from '../fixtures';

/** An independent encoder (Node's zlib), as the spec's Python check uses. */
function zlibPayload(text: string | Buffer, prefix = '1.'): string {
  return (
    prefix +
    deflateRawSync(typeof text === 'string' ? Buffer.from(text, 'utf8') : text, {
      level: 9,
    }).toString('base64url')
  );
}

async function decodedOk(payload: string) {
  const result = await decodeScenePayload(payload);
  if (!result.ok) throw new Error(`expected a scene, got: ${result.message}`);
  return result.scene;
}

async function decodedMessage(payload: string | null): Promise<string> {
  const result = await decodeScenePayload(payload);
  if (result.ok) throw new Error('expected a refusal');
  return result.message;
}

describe('scene link codec', () => {
  it(
    'round-trips 2D and 3D scenes, with the version prefix and base64url without ' + 'padding',
    async () => {
      for (const scene of [VECTOR_SCENE, scene3d(), { ...scene3d(), name: 'Ünïcode ✓ <b>' }]) {
        const payload = await encodeScenePayload(scene);
        expect(payload.startsWith('1.')).toBe(true);
        expect(payload.slice(2)).toMatch(/^[A-Za-z0-9_-]+$/);
        expect(await decodedOk(payload)).toEqual(scene);
      }
    },
  );

  it('decodes the spec test vector from an independent raw-DEFLATE encoder', async () => {
    const text = JSON.stringify(VECTOR_SCENE);
    expect(await decodedOk(zlibPayload(text))).toEqual(JSON.parse(text));
  });

  it('our payload inflates with zlib to the compact JSON text', async () => {
    const payload = await encodeScenePayload(VECTOR_SCENE);
    const { inflateRawSync } = await import('node:zlib');
    expect(inflateRawSync(Buffer.from(payload.slice(2), 'base64url')).toString('utf8')).toBe(
      JSON.stringify(VECTOR_SCENE),
    );
  });

  it('builds <base>#s=<payload>, dropping any fragment of the base', async () => {
    const link = await sceneLink(VECTOR_SCENE, 'https://jet.example/#old');
    expect(link.ok).toBe(true);
    if (!link.ok) return;
    expect(link.url.startsWith('https://jet.example/#s=1.')).toBe(true);
    expect(payloadFromHash(new URL(link.url).hash)).toBe(link.url.split('#s=')[1]);
    expect(link.payloadLength).toBe(link.url.split('#s=')[1].length);
  });

  it('refuses a scene past 8000 characters with the spec message and its length', async () => {
    const big = noisyScene(400);
    const payload = await encodeScenePayload(big);
    expect(payload.length).toBeGreaterThan(MAX_PAYLOAD_CHARS);
    const link = await sceneLink(big, 'http://h/');
    expect(link).toEqual({ ok: false, message: tooLargeMessage(payload.length) });
    expect(tooLargeMessage(9123)).toBe(
      'This scene is too large for a link (9123 characters, the limit is 8000). Save it to the ' +
        'library and share the /p/… link, or export a .jetfield.json file.',
    );
    expect(await decodedMessage(payload)).toBe(tooLargeMessage(payload.length));
  });

  it(
    'fits a small scene and refuses a payload one character past the limit before decoding ' + 'it',
    async () => {
      const small = await sceneLink(noisyScene(20), 'http://h/');
      expect(small.ok).toBe(true);
      const padded = `1.${'A'.repeat(MAX_PAYLOAD_CHARS - 1)}`;
      expect(padded.length).toBe(MAX_PAYLOAD_CHARS + 1);
      expect(await decodedMessage(padded)).toBe(tooLargeMessage(MAX_PAYLOAD_CHARS + 1));
    },
  );

  it('reports each decoding step with the spec message', async () => {
    expect(await decodedMessage(null)).toBe(MESSAGES.noScene);
    expect(await decodedMessage('abc')).toBe(MESSAGES.noScene);
    expect(await decodedMessage(zlibPayload('{}', ''))).toBe(MESSAGES.noScene);
    expect(await decodedMessage(zlibPayload(JSON.stringify(VECTOR_SCENE), '2.'))).toBe(
      newerFormatMessage(2),
    );
    expect(newerFormatMessage(2)).toBe(
      'This link was made by a newer Jetfield (link format 2); this one reads format 1.',
    );
    expect(await decodedMessage('1.ab+c/')).toBe(MESSAGES.notBase64);
    // length 1 mod 4 is never base64
    expect(await decodedMessage('1.abcde')).toBe(MESSAGES.notBase64);
    expect(
      await decodedMessage(`1.${Buffer.from('not deflate at all, really').toString('base64url')}`),
    ).toBe(MESSAGES.cannotDecompress);
    expect(await decodedMessage(zlibPayload('[1, 2]'))).toBe(MESSAGES.notScene);
    expect(await decodedMessage(zlibPayload('{"schemaVersion":'))).toBe(MESSAGES.notScene);
    expect(await decodedMessage(zlibPayload(Buffer.from([0x7b, 0xff, 0xfe, 0x7d])))).toBe(
      MESSAGES.notScene,
    );
  });

  it('stops inflating past 1,000,000 bytes', async () => {
    const bomb = zlibPayload(`{"x":"${' '.repeat(MAX_INFLATED_BYTES)}"}`);
    expect(bomb.length).toBeLessThan(MAX_PAYLOAD_CHARS);
    expect(await decodedMessage(bomb)).toBe(MESSAGES.inflatedTooLarge);
  });

  it(
    'refuses invalid scenes with the validator message and JSON pointer, and newer schema ' +
      'versions',
    async () => {
      const missing = {
        ...VECTOR_SCENE,
        particles: [{ position: [0, 0], order: 0, momentum: [1, 0] }],
      };
      expect(await decodedMessage(zlibPayload(JSON.stringify(missing)))).toBe(
        "This link's scene was not opened: sigma is required at /particles/0/sigma",
      );
      expect(
        await decodedMessage(zlibPayload(JSON.stringify({ ...VECTOR_SCENE, schemaVersion: 7 }))),
      ).toBe(
        "This link's scene was not opened: schemaVersion 7 is newer than this Jetfield supports " +
          "(1)",
      );
    },
  );

  it('finds s= among other fragment parameters and ignores unknown ones', () => {
    expect(payloadFromHash('#s=1.abc&v=2')).toBe('1.abc');
    expect(payloadFromHash('v=2&s=1.xyz')).toBe('1.xyz');
    expect(payloadFromHash('#scene=1.abc')).toBeNull();
    expect(payloadFromHash('')).toBeNull();
  });
});
