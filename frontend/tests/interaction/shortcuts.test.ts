import { describe, expect, it } from 'vitest';
import { actionForKey, isTextEntry, SHORTCUTS } from '../../src/interaction/shortcuts';

const key = (
  k: string,
  mods: Partial<{ ctrlKey: boolean; metaKey: boolean; shiftKey: boolean; altKey: boolean }> = {},
) => ({
  key: k,
  ctrlKey: false,
  metaKey: false,
  shiftKey: false,
  altKey: false,
  ...mods,
});

describe('actionForKey', () => {
  it('maps the documented shortcuts', () => {
    expect(actionForKey(key('v'))).toBe('tool-select');
    expect(actionForKey(key('A', { shiftKey: true }))).toBe('tool-add');
    expect(actionForKey(key('c'))).toBe('tool-curve');
    expect(actionForKey(key('Delete'))).toBe('delete');
    expect(actionForKey(key('d', { ctrlKey: true }))).toBe('duplicate');
    expect(actionForKey(key('z', { ctrlKey: true }))).toBe('undo');
    expect(actionForKey(key('Z', { ctrlKey: true, shiftKey: true }))).toBe('redo');
    expect(actionForKey(key('z', { metaKey: true, shiftKey: true }))).toBe('redo');
    expect(actionForKey(key('?', { shiftKey: true }))).toBe('help');
    expect(actionForKey(key('Enter'))).toBe('finish-curve');
    expect(actionForKey(key('Escape'))).toBe('cancel');
  });

  it('ignores other keys and letters with Alt or Ctrl', () => {
    expect(actionForKey(key('x'))).toBeNull();
    expect(actionForKey(key('v', { altKey: true }))).toBeNull();
    expect(actionForKey(key('v', { ctrlKey: true }))).toBeNull();
  });

  it('lists every action in the help table once', () => {
    const actions = SHORTCUTS.map((s) => s.action);
    expect(new Set(actions).size).toBe(actions.length);
    expect(actions).toEqual(
      expect.arrayContaining([
        'tool-select',
        'tool-add',
        'tool-curve',
        'delete',
        'duplicate',
        'undo',
        'redo',
        'help',
      ]),
    );
  });
});

describe('isTextEntry', () => {
  it('is true for text fields, false for buttons and the canvas', () => {
    expect(isTextEntry({ tagName: 'INPUT', type: 'text' })).toBe(true);
    expect(isTextEntry({ tagName: 'select' })).toBe(true);
    expect(isTextEntry({ tagName: 'INPUT', type: 'checkbox' })).toBe(false);
    expect(isTextEntry({ tagName: 'CANVAS' })).toBe(false);
    expect(isTextEntry(null)).toBe(false);
  });
});

describe('the smoke tool shortcut', () => {
  it('S selects the smoke tool and the help table lists it', () => {
    expect(actionForKey(key('s'))).toBe('tool-smoke');
    expect(actionForKey(key('S', { shiftKey: true }))).toBe('tool-smoke');
    expect(SHORTCUTS.find((s) => s.action === 'tool-smoke')?.keys).toBe('S');
  });
});
