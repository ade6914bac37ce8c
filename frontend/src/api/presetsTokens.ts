/**
 * The edit tokens this browser holds, by preset id, kept in localStorage under one key.
 *
 * The server answers a preset's token once (save, duplicate); whoever holds it may rename,
 * version, publish and delete that preset. Scripts of this origin can read localStorage, which
 * is why the page runs only its own scripts (the server's Content-Security-Policy). Without a
 * usable localStorage (private mode, blocked storage) the tokens last as long as the page.
 */

/** What the store needs of `window.localStorage`. */
export interface StorageLike {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
  removeItem(key: string): void;
}

export const TOKENS_KEY = 'jetfield.editTokens';

/** What an edit token looks like (the server's `EDIT_TOKEN_PATTERN`). */
export const EDIT_TOKEN = /^[A-Za-z0-9_-]{16,128}$/;

/** The server refuses more tokens than this in one owned-presets query. */
export const MAX_OWNED_TOKENS = 500;

/** localStorage when the page can use it, else null (the store then keeps tokens in memory). */
export function browserStorage(): StorageLike | null {
  try {
    const storage = globalThis.localStorage;
    if (storage === undefined) return null;
    const probe = `${TOKENS_KEY}.probe`;
    storage.setItem(probe, '1');
    storage.removeItem(probe);
    return storage;
  } catch {
    return null;
  }
}

export class EditTokens {
  private memory: Record<string, string> = {};

  constructor(private storage: StorageLike | null = browserStorage()) {}

  /** The token of preset `id`, or null when this browser cannot edit it. */
  get(id: string): string | null {
    const all = this.read();
    return Object.hasOwn(all, id) ? all[id] : null;
  }

  has(id: string): boolean {
    return this.get(id) !== null;
  }

  set(id: string, token: string): void {
    if (!EDIT_TOKEN.test(token)) return;
    const all = this.read();
    delete all[id]; // re-inserted last: the newest tokens are the ones sent when there are many
    all[id] = token;
    this.write(all);
  }

  forget(id: string): void {
    const all = this.read();
    if (!Object.hasOwn(all, id)) return;
    delete all[id];
    this.write(all);
  }

  /** Every token, oldest first; at most `limit` of the newest. */
  all(limit = MAX_OWNED_TOKENS): Record<string, string> {
    return Object.fromEntries(Object.entries(this.read()).slice(-limit));
  }

  private read(): Record<string, string> {
    if (this.storage === null) return { ...this.memory };
    let parsed: unknown;
    try {
      parsed = JSON.parse(this.storage.getItem(TOKENS_KEY) ?? '{}');
    } catch {
      return {}; // a damaged entry holds nothing usable; the next write replaces it
    }
    if (typeof parsed !== 'object' || parsed === null || Array.isArray(parsed)) return {};
    return Object.fromEntries(
      Object.entries(parsed).filter(
        (entry): entry is [string, string] =>
          typeof entry[1] === 'string' && EDIT_TOKEN.test(entry[1]),
      ),
    );
  }

  private write(all: Record<string, string>): void {
    if (this.storage === null) {
      this.memory = all;
      return;
    }
    try {
      this.storage.setItem(TOKENS_KEY, JSON.stringify(all));
    } catch {
      // storage full or blocked: keep the tokens for this page at least
      this.storage = null;
      this.memory = all;
    }
  }
}

let shared: EditTokens | null = null;

/**
 * The page's one token store (the client, the share dialog): when localStorage is unusable, the
 * tokens live in this instance's memory, so every part of the page has to use the same one.
 */
export function pageTokens(): EditTokens {
  shared ??= new EditTokens();
  return shared;
}
