import { describe, expect, it } from 'vitest';
import {
  SESSION_CLOSED_MESSAGE,
  SessionClient,
  sessionUrl,
  type SocketLike,
} from '../../src/api/session';
import { emptyScene, type JetfieldScene } from '../../src/model/document';
import { EXAMPLES_DIR, readBuffer, readJson } from './sessionExamples';

const scene: JetfieldScene = {
  ...emptyScene(2, { min: [-1, -1], max: [1, 1] }),
  particles: [{ position: [0, 0], sigma: 0.3, order: 0, momentum: [1, 0] }],
};

class FakeSocket implements SocketLike {
  binaryType = 'blob';
  readyState = 0;
  sent: unknown[] = [];
  closed = false;
  onopen: ((event: unknown) => void) | null = null;
  onmessage: ((event: { data: unknown }) => void) | null = null;
  onclose: ((event: unknown) => void) | null = null;
  onerror: ((event: unknown) => void) | null = null;
  constructor(readonly url: string) {}
  send(data: string): void {
    this.sent.push(JSON.parse(data));
  }
  close(): void {
    this.closed = true;
  }
  open(): void {
    this.readyState = 1;
    this.onopen?.({});
  }
  deliver(data: unknown): void {
    this.onmessage?.({ data });
  }
  drop(): void {
    this.readyState = 3;
    this.onclose?.({});
  }
}

function setup() {
  const sockets: FakeSocket[] = [];
  const client = new SessionClient({
    url: 'ws://test/api/session',
    settings: { maxLines: 30 },
    createSocket: (url) => {
      const s = new FakeSocket(url);
      sockets.push(s);
      return s;
    },
  });
  const seen: string[] = [];
  client.events.on('pending', ({ revision }) => seen.push(`pending ${revision}`));
  client.events.on('solve', ({ revision }) => seen.push(`solve ${revision}`));
  client.events.on('lines', ({ revision, pass, lines }) =>
    seen.push(`lines ${revision} ${pass} ${lines.length}`),
  );
  client.events.on('done', ({ revision, lines }) => seen.push(`done ${revision} ${lines.length}`));
  client.events.on('error', ({ revision, error }) =>
    seen.push(`error ${revision} ${error.describe()}`),
  );
  return { client, sockets, seen };
}

const text = (name: string) => JSON.stringify(readJson(EXAMPLES_DIR + name));
const withRevision = (name: string, revision: number) =>
  JSON.stringify({ ...readJson<object>(EXAMPLES_DIR + name), revision });

describe('SessionClient', () => {
  it('builds the ws URL from the page location', () => {
    expect(sessionUrl({ protocol: 'http:', host: '127.0.0.1:8000' })).toBe(
      'ws://127.0.0.1:8000/api/session',
    );
    expect(sessionUrl({ protocol: 'https:', host: 'example.org' })).toBe(
      'wss://example.org/api/session',
    );
  });

  it('while connecting keeps only the newest scene, and sends it on open with the settings', () => {
    const { client, sockets } = setup();
    client.send(scene, 1);
    client.send(scene, 2);
    expect(sockets).toHaveLength(1);
    expect(sockets[0].binaryType).toBe('arraybuffer');
    expect(sockets[0].sent).toEqual([]);
    sockets[0].open();
    expect(sockets[0].sent).toEqual([
      { type: 'scene', revision: 2, scene, settings: { maxLines: 30 } },
    ]);
    client.send(scene, 3);
    expect(sockets[0].sent).toHaveLength(1); // paced: 2 has not answered yet
    sockets[0].deliver(withRevision('done.json', 2));
    expect(sockets[0].sent.map((m) => (m as { revision: number }).revision)).toEqual([2, 3]);
  });

  it('paced: edits made while a revision is outstanding wait as the newest one, sent at its ' +
      'first ' +
      'batch', () => {
    const { client, sockets, seen } = setup();
    client.send(scene, 7);
    sockets[0].open();
    for (const r of [8, 9, 10]) client.send(scene, r);
    const sent = () => sockets[0].sent.map((m) => (m as { revision: number }).revision);
    expect(sent()).toEqual([7]);
    expect(client.revision).toBe(10);
    sockets[0].deliver(text('solve.json')); // revision 7's solve: not yet a picture, keep waiting
    expect(sent()).toEqual([7]);
    // revision 7's first lines: shown, then 10 goes out
    sockets[0].deliver(readBuffer(EXAMPLES_DIR + 'batch_2d.bin'));
    expect(sent()).toEqual([7, 10]);
    sockets[0].deliver(text('done.json')); // 7's done: stale now
    sockets[0].deliver(withRevision('done.json', 10));
    expect(seen).toEqual([
      'pending 7',
      'pending 8',
      'pending 9',
      'pending 10',
      'solve 7',
      'lines 7 full 2',
      'done 10 0',
    ]);
    expect(client.ignored).toBe(1);
    client.send(scene, 11); // nothing outstanding: at once
    expect(sent()).toEqual([7, 10, 11]);
  });

  it('marks a gesture step interactive, and only then', () => {
    const { client, sockets } = setup();
    client.send(scene, 1, { interactive: true });
    sockets[0].open();
    sockets[0].deliver(withRevision('done.json', 1));
    client.send(scene, 2);
    expect(sockets[0].sent).toEqual([
      { type: 'scene', revision: 1, scene, settings: { maxLines: 30 }, interactive: true },
      { type: 'scene', revision: 2, scene, settings: { maxLines: 30 } },
    ]);
  });

  it('paced: an error or an unreadable frame also lets the waiting edit go', () => {
    const { client, sockets } = setup();
    client.send(scene, 8);
    sockets[0].open();
    client.send(scene, 9);
    sockets[0].deliver(text('error.json')); // revision 8
    client.send(scene, 10);
    sockets[0].deliver(new ArrayBuffer(8));
    expect(sockets[0].sent.map((m) => (m as { revision: number }).revision)).toEqual([8, 9, 10]);
  });

  it('paced: an edit waiting when the connection drops is reported lost, and the next edit ' +
      'reconnects', () => {
    const { client, sockets, seen } = setup();
    client.send(scene, 1);
    sockets[0].open();
    client.send(scene, 2);
    sockets[0].drop();
    expect(seen.at(-1)).toBe(`error 2 ${SESSION_CLOSED_MESSAGE}`);
    client.send(scene, 3);
    sockets[1].open();
    expect(sockets[1].sent.map((m) => (m as { revision: number }).revision)).toEqual([3]);
  });

  it('refuses a revision that does not increase, queued ones included', () => {
    const { client, sockets } = setup();
    client.send(scene, 4);
    sockets[0].open();
    client.send(scene, 5);
    expect(() => client.send(scene, 5)).toThrow(/revision must be > 5, got 5/);
  });

  it('decodes the shared examples and reports only the newest revision', () => {
    const { client, sockets, seen } = setup();
    client.send(scene, 7);
    sockets[0].open();
    sockets[0].deliver(text('solve.json'));
    sockets[0].deliver(readBuffer(EXAMPLES_DIR + 'batch_2d.bin'));
    client.send(scene, 8);
    sockets[0].deliver(text('done.json')); // revision 7: stale now
    sockets[0].deliver(text('error.json')); // revision 8
    expect(seen).toEqual([
      'pending 7',
      'solve 7',
      'lines 7 full 2',
      'pending 8',
      'error 8 -1 is not greater than 0 (at /scene/particles/1/sigma)',
    ]);
    expect(client.ignored).toBe(1);
  });

  it('reports a malformed frame and a lost connection, then reconnects on the next edit', () => {
    const { client, sockets, seen } = setup();
    client.send(scene, 1);
    sockets[0].open();
    sockets[0].deliver(new ArrayBuffer(8));
    sockets[0].drop();
    expect(seen.slice(1)).toEqual([
      'error 1 malformed streamline batch: need at least 24 bytes, got 8',
      `error 1 ${SESSION_CLOSED_MESSAGE}`,
    ]);
    client.send(scene, 2);
    expect(sockets).toHaveLength(2);
    sockets[1].open();
    expect(sockets[1].sent).toHaveLength(1);
  });

  it('a skipped revision makes the older results stale without sending anything', () => {
    const { client, sockets, seen } = setup();
    client.send(scene, 1);
    sockets[0].open();
    client.skip(2);
    sockets[0].deliver(text('error_without_revision.json'));
    sockets[0].deliver(readBuffer(EXAMPLES_DIR + 'batch_3d_coarse.bin'));
    expect(sockets[0].sent).toHaveLength(1);
    expect(seen).toEqual(['pending 1', 'error null message is not valid JSON']);
  });
});
