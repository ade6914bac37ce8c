import { Emitter } from './emitter';

/** A reversible change of the document. */
export interface Command {
  readonly type: string;
  execute(): void;
  undo(): void;
  toJSON(): { type: string; [key: string]: unknown };
}

export interface HistoryEvents {
  changed: { canUndo: boolean; canRedo: boolean };
}

/** Runs commands and keeps the undo and redo stacks. */
export class History {
  readonly events = new Emitter<HistoryEvents>();
  private readonly done: Command[] = [];
  private readonly undone: Command[] = [];

  get canUndo(): boolean {
    return this.done.length > 0;
  }

  get canRedo(): boolean {
    return this.undone.length > 0;
  }

  execute(command: Command): void {
    command.execute();
    this.done.push(command);
    this.undone.length = 0;
    this.notify();
  }

  /** Undo the last command; returns false when there is nothing to undo. */
  undo(): boolean {
    const command = this.done.pop();
    if (!command) return false;
    command.undo();
    this.undone.push(command);
    this.notify();
    return true;
  }

  /** Redo the last undone command; returns false when there is nothing to redo. */
  redo(): boolean {
    const command = this.undone.pop();
    if (!command) return false;
    command.execute();
    this.done.push(command);
    this.notify();
    return true;
  }

  toJSON(): { done: unknown[]; undone: unknown[] } {
    return { done: this.done.map((c) => c.toJSON()), undone: this.undone.map((c) => c.toJSON()) };
  }

  private notify(): void {
    this.events.emit('changed', { canUndo: this.canUndo, canRedo: this.canRedo });
  }
}
