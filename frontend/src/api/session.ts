/**
 * Client of the live session (WebSocket /api/session): sends the scene with an increasing
 * revision on every edit, decodes the binary batches and reports only the newest revision's
 * results, progressively.
 */
import type { JetfieldScene } from '../model/generated/scene';
import { Emitter } from '../model/emitter';
import { BatchFormatError, type BatchPass, decodeBatch } from './binaryBatch';
import { ApiError } from './errors';
import { type Incoming, RevisionFilter } from './revisionFilter';
import {
  type DoneMessage,
  parseServerMessage,
  type SceneMessage,
  type SessionSettings,
  type SolveMessage,
} from './sessionMessages';
import type { Polyline } from './types';

export const SESSION_PATH = '/api/session';
export const SESSION_CLOSED_MESSAGE = 'cannot reach the server (the live session closed)';

/** The part of the browser's WebSocket the client uses (tests pass a fake). */
export interface SocketLike {
  binaryType: string;
  readonly readyState: number;
  send(data: string): void;
  close(): void;
  onopen: ((event: unknown) => void) | null;
  onmessage: ((event: { data: unknown }) => void) | null;
  onclose: ((event: unknown) => void) | null;
  onerror: ((event: unknown) => void) | null;
}

export type SocketFactory = (url: string) => SocketLike;

const OPEN = 1;

export interface SessionEvents {
  pending: { revision: number };
  solve: { revision: number; message: SolveMessage };
  lines: { revision: number; pass: BatchPass; lines: Polyline[] };
  done: { revision: number; message: DoneMessage; lines: Polyline[] };
  error: { revision: number | null; error: ApiError };
}

export interface SessionClientOptions {
  /** ws:// or wss:// URL of the session endpoint. */
  url: string;
  createSocket?: SocketFactory;
  settings?: SessionSettings;
}

/** ws(s)://host/api/session for a page served from `location`. */
export function sessionUrl(location: { protocol: string; host: string }): string {
  return `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}${SESSION_PATH}`;
}

export class SessionClient {
  readonly events = new Emitter<SessionEvents>();
  private readonly filter = new RevisionFilter();
  private readonly createSocket: SocketFactory;
  private socket: SocketLike | null = null;
  /** The newest scene message not yet written to the socket (only the latest is kept). */
  private unsent: SceneMessage | null = null;

  constructor(private readonly options: SessionClientOptions) {
    this.createSocket = options.createSocket ?? ((url) => new WebSocket(url) as unknown as SocketLike);
  }

  /** The newest revision sent. */
  get revision(): number {
    return this.filter.revision;
  }

  /** Messages ignored because they carried an older revision. */
  get ignored(): number {
    return this.filter.ignored;
  }

  /** Send `scene` as `revision` (must increase); results of older revisions are ignored from now on. */
  send(scene: JetfieldScene, revision: number): void {
    this.filter.begin(revision);
    const message: SceneMessage = { type: 'scene', revision, scene };
    if (this.options.settings) message.settings = this.options.settings;
    this.unsent = message;
    this.events.emit('pending', { revision });
    this.flush();
  }

  /** Mark `revision` as the newest without asking for anything (e.g. an empty scene). */
  skip(revision: number): void {
    this.filter.begin(revision, false);
    this.unsent = null;
  }

  close(): void {
    const socket = this.socket;
    this.socket = null;
    if (socket) {
      socket.onclose = null;
      socket.close();
    }
  }

  private flush(): void {
    if (!this.unsent) return;
    const socket = this.socket ?? this.connect();
    if (socket.readyState !== OPEN) return; // sent from onopen
    socket.send(JSON.stringify(this.unsent));
    this.unsent = null;
  }

  private connect(): SocketLike {
    const socket = this.createSocket(this.options.url);
    socket.binaryType = 'arraybuffer';
    socket.onopen = () => this.flush();
    socket.onmessage = (event) => this.receive(event.data);
    socket.onerror = () => undefined; // onclose follows and reports
    socket.onclose = () => this.lost(socket);
    this.socket = socket;
    return socket;
  }

  private lost(socket: SocketLike): void {
    if (this.socket !== socket) return;
    this.socket = null;
    this.unsent = null;
    if (this.filter.pending) {
      const revision = this.filter.revision;
      this.filter.settle();
      this.events.emit('error', { revision, error: new ApiError(0, SESSION_CLOSED_MESSAGE) });
    }
  }

  private receive(data: unknown): void {
    let incoming: Incoming;
    try {
      incoming =
        typeof data === 'string'
          ? { kind: 'json', message: parseServerMessage(data) }
          : { kind: 'batch', batch: decodeBatch(data as ArrayBuffer) };
    } catch (error) {
      const message = error instanceof ApiError || error instanceof BatchFormatError ? error.message : String(error);
      this.events.emit('error', { revision: this.filter.revision, error: new ApiError(0, message) });
      return;
    }
    const update = this.filter.accept(incoming);
    if (!update) return;
    switch (update.type) {
      case 'solve':
        this.events.emit('solve', { revision: update.revision, message: update.message });
        break;
      case 'lines':
        this.events.emit('lines', { revision: update.revision, pass: update.pass, lines: update.lines });
        break;
      case 'done':
        this.events.emit('done', { revision: update.revision, message: update.message, lines: update.lines });
        break;
      case 'error':
        this.events.emit('error', {
          revision: update.revision,
          error: new ApiError(0, update.message.message, update.message.path),
        });
        break;
    }
  }
}
