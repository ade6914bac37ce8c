import { describe, expect, it } from 'vitest';
import { type Command, History } from '../../src/model/history';

function counter() {
  const state = { value: 0 };
  const add = (n: number): Command => ({
    type: 'add',
    execute: () => void (state.value += n),
    undo: () => void (state.value -= n),
    toJSON: () => ({ type: 'add', n }),
  });
  return { state, add };
}

describe('History', () => {
  it('undoes and redoes in stack order', () => {
    const { state, add } = counter();
    const history = new History();
    history.execute(add(1));
    history.execute(add(10));
    expect(state.value).toBe(11);
    expect(history.undo()).toBe(true);
    expect(state.value).toBe(1);
    expect(history.undo()).toBe(true);
    expect(state.value).toBe(0);
    expect(history.undo()).toBe(false);
    expect(history.redo()).toBe(true);
    expect(history.redo()).toBe(true);
    expect(state.value).toBe(11);
    expect(history.redo()).toBe(false);
  });

  it('drops the redo stack when a new command runs', () => {
    const { state, add } = counter();
    const history = new History();
    history.execute(add(1));
    history.undo();
    history.execute(add(5));
    expect(history.canRedo).toBe(false);
    expect(history.redo()).toBe(false);
    expect(state.value).toBe(5);
    expect(history.toJSON()).toEqual({ done: [{ type: 'add', n: 5 }], undone: [] });
  });

  it('announces whether undo and redo are possible after each step', () => {
    const { add } = counter();
    const history = new History();
    const seen: Array<[boolean, boolean]> = [];
    history.events.on('changed', ({ canUndo, canRedo }) => seen.push([canUndo, canRedo]));
    history.execute(add(1));
    history.undo();
    history.redo();
    expect(seen).toEqual([
      [true, false],
      [false, true],
      [true, false],
    ]);
  });
});
