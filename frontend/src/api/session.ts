/**
 * Client of the live session (WebSocket /api/session): sends the scene with an increasing
 * revision on every edit, decodes the binary batches and reports only the newest revision's
 * results, progressively.
 *
 * Paced: at most one revision is outstanding until its first result (a streamline batch, done
 * or error) is back; edits made meanwhile wait as one newest scene, sent the moment that result
 * arrives. A drag at 60 pointer moves per second otherwise makes the server start and cancel
 * every revision before any shows (latest wins on the server), so the lines stand still until
 * the pointer stops; paced, each revision the server takes shows at least its coarse pass.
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
  /** The revision written and not yet answered with a first result (null: none). */
  private outstanding: number | null = null;

  constructor(private readonly options: SessionClientOptions) {
    this.createSocket =
      options.createSocket ?? ((url) => new WebSocket(url) as unknown as SocketLike);
  }

  /** The newest revision asked for (sent, or waiting to be sent). */
  get revision(): number {
    return this.unsent?.revision ?? this.filter.revision;
  }

  /** Messages ignored because they carried an older revision. */
  get ignored(): number {
    return this.filter.ignored;
  }

  /**
   * Send `scene` as `revision` (must increase); results of older revisions are ignored from now on.
   * `interactive`: one step of a gesture in progress (a drag), more are coming; the server sends
   * its coarse pass and holds the full pass back for the next step (session-binary.md).
   */
  send(
    scene: JetfieldScene,
    revision: number,
    { interactive = false }: { interactive?: boolean } = {},
  ): void {
    if (!(revision > this.revision))
      throw new RangeError(`revision must be > ${this.revision}, got ${revision}`);
    const message: SceneMessage = { type: 'scene', revision, scene };
    if (this.options.settings) message.settings = this.options.settings;
    if (interactive) message.interactive = true;
    this.unsent = message;
    this.events.emit('pending', { revision });
    this.flush();
  }

  /** Mark `revision` as the newest without asking for anything (e.g. an empty scene). */
  skip(revision: number): void {
    this.filter.begin(revision, false);
    this.unsent = null;
    this.outstanding = null;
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
    if (!this.unsent || this.outstanding !== null) return;
    const socket = this.socket ?? this.connect();
    if (socket.readyState !== OPEN) return; // sent from onopen
    const message = this.unsent;
    this.unsent = null;
    this.filter.begin(message.revision);
    this.outstanding = message.revision;
    socket.send(JSON.stringify(message));
  }

  /** The outstanding revision answered (or can no longer be): the waiting scene goes out. */
  private answered(revision: number | null): void {
    if (this.outstanding === null || (revision !== null && revision !== this.outstanding)) return;
    this.outstanding = null;
    this.flush();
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
    this.outstanding = null;
    if (this.unsent) {
      // never sent: it becomes the newest revision, answered with the connection's loss below
      this.filter.begin(this.unsent.revision);
      this.unsent = null;
    }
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
      const message =
        error instanceof ApiError || error instanceof BatchFormatError
          ? error.message
          : String(error);
      this.events.emit('error', {
        revision: this.filter.revision,
        error: new ApiError(0, message),
      });
      this.answered(null); // its revision cannot be told: do not wait on it
      return;
    }
    const update = this.filter.accept(incoming);
    if (!update) return;
    this.deliver(update);
    if (update.type !== 'solve') this.answered(update.revision);
  }

  private deliver(update: NonNullable<ReturnType<RevisionFilter['accept']>>): void {
    switch (update.type) {
      case 'solve':
        this.events.emit('solve', { revision: update.revision, message: update.message });
        break;
      case 'lines':
        this.events.emit('lines', {
          revision: update.revision,
          pass: update.pass,
          lines: update.lines,
        });
        break;
      case 'done':
        this.events.emit('done', {
          revision: update.revision,
          message: update.message,
          lines: update.lines,
        });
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
