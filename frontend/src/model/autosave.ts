/**
 * Autosave: the scene is written to a Storage-like store (localStorage in the browser, injected)
 * after every change, debounced, and read back on load. Stored data that is not JSON or not a
 * valid scene is refused with a message: the current scene is kept, and the refused text is
 * moved aside (`<key>.rejected`) so the next save cannot destroy it unseen.
 */
import type { EditorDocument, JetfieldScene } from './document';
import { checkScene } from './sceneSemantics';
import { formatSceneErrors } from './validateScene';
import { globalTimers, type TimerLike } from './timers';

/** The part of the Web Storage API autosave uses. */
export interface StorageLike {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
  removeItem(key: string): void;
}

export interface AutosaveOptions {
  /** Storage key (default "jetfield.scene"). */
  key?: string;
  /** Debounce delay in ms (default 500). */
  delayMs?: number;
  /** Timers (default the global ones; injected in tests). */
  timers?: TimerLike;
  /** Called when a save fails (quota, private mode): the editor shows it. */
  onError?: (message: string) => void;
  /** Editor state saved beside the scene (under `<key>.editor`) and handed back after a restore. */
  sidecar?: AutosaveSidecar;
}

/** Editor-side state kept with the scene (not part of the scene document). */
export interface AutosaveSidecar {
  save(doc: EditorDocument): unknown;
  restore(value: unknown, doc: EditorDocument): void;
}

export type RestoreResult =
  | { readonly status: 'restored'; readonly scene: JetfieldScene }
  | { readonly status: 'empty' }
  | { readonly status: 'refused'; readonly message: string };

export const DEFAULT_AUTOSAVE_KEY = 'jetfield.scene';

/** Read and check the stored scene without touching any document. */
export function readStoredScene(
  storage: StorageLike,
  key: string = DEFAULT_AUTOSAVE_KEY,
): RestoreResult {
  let text: string | null;
  try {
    text = storage.getItem(key);
  } catch (error) {
    return {
      status: 'refused',
      message: `cannot read the autosaved scene: ${(error as Error).message}`,
    };
  }
  if (text === null) return { status: 'empty' };
  let value: unknown;
  try {
    value = JSON.parse(text);
  } catch {
    return {
      status: 'refused',
      message:
        'the autosaved scene is not JSON; it was kept aside and the current scene is unchanged',
    };
  }
  const result = checkScene(value);
  if (!result.ok) {
    return {
      status: 'refused',
      message: `the autosaved scene is not valid (${formatSceneErrors(result.errors)}); it was ` +
          `kept aside and the current scene is unchanged`,
    };
  }
  return { status: 'restored', scene: result.scene };
}

export class Autosave {
  readonly key: string;
  readonly delayMs: number;
  private readonly timers: TimerLike;
  private readonly onError: (message: string) => void;
  private pending: unknown = null;
  private readonly stop: () => void;
  private readonly sidecar: AutosaveSidecar | null;

  constructor(
    private readonly doc: EditorDocument,
    private readonly storage: StorageLike,
    options: AutosaveOptions = {},
  ) {
    this.key = options.key ?? DEFAULT_AUTOSAVE_KEY;
    this.delayMs = options.delayMs ?? 500;
    if (!(this.delayMs >= 0)) throw new RangeError(`delayMs must be >= 0, got ${this.delayMs}`);
    this.timers = options.timers ?? globalTimers;
    this.onError = options.onError ?? (() => undefined);
    this.sidecar = options.sidecar ?? null;
    this.stop = doc.events.on('changed', () => this.schedule());
  }

  /** Whether a save is waiting for the debounce delay. */
  get isPending(): boolean {
    return this.pending !== null;
  }

  /**
   * Load the stored scene into the document (outside the history). On refusal the document is
   * untouched and the stored text moves to `<key>.rejected`.
   */
  restore(): RestoreResult {
    const result = readStoredScene(this.storage, this.key);
    if (result.status === 'restored') {
      this.doc.reset(result.scene);
      this.cancel(); // what was just read needs no save
      this.restoreSidecar();
    } else if (result.status === 'refused') {
      this.setAside();
    }
    return result;
  }

  /** Save now if a save is pending. */
  flush(): void {
    if (this.pending === null) return;
    this.cancel();
    this.save();
  }

  /** Stop listening (pending saves are flushed). */
  dispose(): void {
    this.flush();
    this.stop();
  }

  private schedule(): void {
    if (this.pending !== null) this.timers.clearTimeout(this.pending);
    this.pending = this.timers.setTimeout(() => {
      this.pending = null;
      this.save();
    }, this.delayMs);
  }

  private cancel(): void {
    if (this.pending !== null) this.timers.clearTimeout(this.pending);
    this.pending = null;
  }

  private save(): void {
    try {
      this.storage.setItem(this.key, JSON.stringify(this.doc.scene));
      if (this.sidecar)
        this.storage.setItem(`${this.key}.editor`, JSON.stringify(this.sidecar.save(this.doc)));
    } catch (error) {
      this.onError(`autosave failed: ${(error as Error).message}`);
    }
  }

  /** Editor state is a convenience: unreadable state is dropped, the scene stays. */
  private restoreSidecar(): void {
    if (!this.sidecar) return;
    let value: unknown;
    try {
      const text = this.storage.getItem(`${this.key}.editor`);
      value = text === null ? null : JSON.parse(text);
    } catch {
      value = null;
    }
    this.sidecar.restore(value, this.doc);
  }

  private setAside(): void {
    try {
      const text = this.storage.getItem(this.key);
      if (text !== null) this.storage.setItem(`${this.key}.rejected`, text);
      this.storage.removeItem(this.key);
    } catch (error) {
      this.onError(`cannot set the refused autosave aside: ${(error as Error).message}`);
    }
  }
}
