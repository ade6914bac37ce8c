import { Emitter } from './emitter';

/** A reversible change of the document. */
export interface Command {
  readonly type: string;
  execute(): void;
  undo(): void;
  toJSON(): { type: string; [key: string]: unknown };
  /**
   * Commands with the same non-empty merge key that follow each other quickly (slider drags)
   * become one undo step: the earlier command absorbs the later one.
   */
  readonly mergeKey?: string;
  /** Take over the effect of `next` (already executed), keeping this command's undo state. */
  absorb?(next: Command): void;
}

export type HistoryAction = 'execute' | 'merge' | 'undo' | 'redo' | 'clear';

export interface HistoryEvents {
  changed: {
    canUndo: boolean;
    canRedo: boolean;
    undoCount: number;
    redoCount: number;
    action: HistoryAction;
  };
}

export interface HistoryOptions {
  /** Most undo steps kept; the oldest are dropped beyond it (default 500). */
  limit?: number;
  /** Consecutive mergeable commands at most this far apart (ms) merge (default 1000). */
  mergeWindowMs?: number;
  /** Clock in ms (injected in tests). */
  now?: () => number;
}

/** Runs commands and keeps the undo and redo stacks. */
export class History {
  readonly events = new Emitter<HistoryEvents>();
  readonly limit: number;
  readonly mergeWindowMs: number;
  private readonly now: () => number;
  private readonly done: Command[] = [];
  private readonly undone: Command[] = [];
  private lastTime = Number.NEGATIVE_INFINITY;
  private sealed = true;

  constructor(options: HistoryOptions = {}) {
    const limit = options.limit ?? 500;
    if (!(Number.isInteger(limit) && limit >= 1))
      throw new RangeError(`limit must be an integer >= 1, got ${limit}`);
    const window = options.mergeWindowMs ?? 1000;
    if (!(window >= 0)) throw new RangeError(`mergeWindowMs must be >= 0, got ${window}`);
    this.limit = limit;
    this.mergeWindowMs = window;
    this.now = options.now ?? (() => Date.now());
  }

  get canUndo(): boolean {
    return this.done.length > 0;
  }

  get canRedo(): boolean {
    return this.undone.length > 0;
  }

  get undoCount(): number {
    return this.done.length;
  }

  get redoCount(): number {
    return this.undone.length;
  }

  execute(command: Command): void {
    command.execute();
    const time = this.now();
    const last = this.done[this.done.length - 1];
    const merges =
      !this.sealed &&
      last !== undefined &&
      last.absorb !== undefined &&
      command.mergeKey !== undefined &&
      command.mergeKey !== '' &&
      last.mergeKey === command.mergeKey &&
      time - this.lastTime <= this.mergeWindowMs;
    this.lastTime = time;
    this.sealed = false;
    this.undone.length = 0;
    if (merges) {
      last.absorb?.(command);
      this.notify('merge');
      return;
    }
    this.done.push(command);
    if (this.done.length > this.limit) this.done.splice(0, this.done.length - this.limit);
    this.notify('execute');
  }

  /**
   * End the current merge run: the next command starts a new undo step (e.g. on slider release).
   */
  seal(): void {
    this.sealed = true;
  }

  /** Undo the last command; returns false when there is nothing to undo. */
  undo(): boolean {
    const command = this.done.pop();
    if (!command) return false;
    this.sealed = true;
    command.undo();
    this.undone.push(command);
    this.notify('undo');
    return true;
  }

  /** Redo the last undone command; returns false when there is nothing to redo. */
  redo(): boolean {
    const command = this.undone.pop();
    if (!command) return false;
    this.sealed = true;
    command.execute();
    this.done.push(command);
    this.notify('redo');
    return true;
  }

  /** Forget every step (after loading a new document outside the history). */
  clear(): void {
    this.done.length = 0;
    this.undone.length = 0;
    this.sealed = true;
    this.notify('clear');
  }

  toJSON(): { done: unknown[]; undone: unknown[] } {
    return { done: this.done.map((c) => c.toJSON()), undone: this.undone.map((c) => c.toJSON()) };
  }

  private notify(action: HistoryAction): void {
    this.events.emit('changed', {
      canUndo: this.canUndo,
      canRedo: this.canRedo,
      undoCount: this.done.length,
      redoCount: this.undone.length,
      action,
    });
  }
}
