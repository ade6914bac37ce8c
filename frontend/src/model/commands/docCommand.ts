/**
 * Base of the document commands: `execute` runs the pure transition `next(state)` and keeps the
 * state before it; `undo` puts that state back. Every mutation goes through a History, so the
 * state at undo time is the one this command produced.
 */
import type { DocState, EditorDocument } from '../document';
import type { Command } from '../history';

export abstract class DocCommand implements Command {
  abstract readonly type: string;
  private before: DocState | null = null;

  constructor(protected readonly doc: EditorDocument) {}

  /** The state after this command, from the state before it (pure; throws on invalid input). */
  protected abstract next(state: DocState): DocState;

  abstract toJSON(): { type: string; [key: string]: unknown };

  execute(): void {
    const before = this.doc.state;
    const after = this.next(before);
    this.before = before;
    this.doc.apply(after, this.type);
  }

  undo(): void {
    if (this.before === null) throw new Error(`${this.type}: undo before execute`);
    this.doc.apply(this.before, this.type);
  }
}

/** Replace the particle at `index` (a new state; the arrays are copied). */
export function withParticleAt(
  state: DocState,
  index: number,
  particle: DocState['scene']['particles'][number],
): DocState {
  const particles = state.scene.particles.slice();
  particles[index] = particle;
  return { ...state, scene: { ...state.scene, particles } };
}

export function withElementAt(
  state: DocState,
  index: number,
  element: DocState['scene']['elements'][number],
): DocState {
  const elements = state.scene.elements.slice();
  elements[index] = element;
  return { ...state, scene: { ...state.scene, elements } };
}

export function indexOfKey(keys: readonly string[], key: string, what: string): number {
  const index = keys.indexOf(key);
  if (index < 0) throw new RangeError(`no ${what} with key ${JSON.stringify(key)}`);
  return index;
}

export function checkKeyList(keys: readonly string[], name: string): string[] {
  if (!Array.isArray(keys) || keys.length === 0 || !keys.every((k) => typeof k === 'string')) {
    throw new RangeError(`${name} must be a non-empty list of keys, got ${JSON.stringify(keys)}`);
  }
  if (new Set(keys).size !== keys.length)
    throw new RangeError(`${name} must not repeat keys, got ${JSON.stringify(keys)}`);
  return [...keys];
}
