import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { Autosave, readStoredScene, type StorageLike } from '../../src/model/autosave';
import { SetKernelACommand } from '../../src/model/commands/setKernelA';
import { EditorDocument } from '../../src/model/document';
import { History } from '../../src/model/history';
import { fixtureDoc, fixtureScene, readExample } from './fixtures';

class MemoryStorage implements StorageLike {
  readonly items = new Map<string, string>();
  writes = 0;
  failWrites = false;
  getItem(key: string): string | null {
    return this.items.get(key) ?? null;
  }
  setItem(key: string, value: string): void {
    if (this.failWrites) throw new Error('QuotaExceededError');
    this.writes += 1;
    this.items.set(key, value);
  }
  removeItem(key: string): void {
    this.items.delete(key);
  }
}

beforeEach(() => vi.useFakeTimers());
afterEach(() => vi.useRealTimers());

describe('Autosave', () => {
  it('saves once per burst of changes, after the debounce delay', () => {
    const doc = fixtureDoc();
    const storage = new MemoryStorage();
    const autosave = new Autosave(doc, storage, { delayMs: 300 });
    const history = new History();
    for (const a of [0.8, 0.6, 0.4]) {
      history.execute(new SetKernelACommand(doc, a));
      vi.advanceTimersByTime(100);
    }
    expect(storage.writes).toBe(0);
    expect(autosave.isPending).toBe(true);
    vi.advanceTimersByTime(300);
    expect(storage.writes).toBe(1);
    expect(JSON.parse(storage.getItem('jetfield.scene') as string)).toEqual(doc.scene);
    autosave.dispose();
  });

  it('restores a saved scene into a fresh document after a "reload"', () => {
    const storage = new MemoryStorage();
    const first = fixtureDoc();
    const saver = new Autosave(first, storage);
    new SetKernelACommand(first, 0.25).execute();
    saver.dispose(); // flushes
    const reloaded = new EditorDocument(readExample('free_0jets_2d.json'));
    const result = new Autosave(reloaded, storage).restore();
    expect(result.status).toBe('restored');
    expect(reloaded.scene).toEqual(first.scene);
    expect(reloaded.state.particleKeys).toHaveLength(first.scene.particles.length);
    expect(storage.writes).toBe(1);
    vi.advanceTimersByTime(1000);
    expect(storage.writes).toBe(1); // restoring does not write back what it read
    expect(reloaded.scene.kernel.a).toBe(0.25);
  });

  it.each([
    ['not JSON', '{"schemaVersion": 1,', /not JSON/],
    [
      'an invalid scene',
      JSON.stringify({ ...fixtureScene(), kernel: { a: 2 } }),
      /not valid \(.* at \/kernel\/a\)/,
    ],
    [
      'a newer version',
      JSON.stringify({ ...fixtureScene(), schemaVersion: 7 }),
      /not valid \(.* at \/schemaVersion\)/,
    ],
  ])(
    'refuses %s with a message, keeps the current scene and sets the text aside',
    (_, text, message) => {
      const storage = new MemoryStorage();
      storage.items.set('jetfield.scene', text);
      const doc = fixtureDoc();
      const before = doc.state;
      const result = new Autosave(doc, storage).restore();
      expect(result.status).toBe('refused');
      expect(result.status === 'refused' && result.message).toMatch(message);
      expect(result.status === 'refused' && result.message).toMatch(/current scene is unchanged/);
      expect(doc.state).toBe(before);
      expect(storage.getItem('jetfield.scene.rejected')).toBe(text);
      expect(storage.getItem('jetfield.scene')).toBeNull();
    },
  );

  it('reports nothing stored as empty, and a failing write through onError', () => {
    const storage = new MemoryStorage();
    expect(readStoredScene(storage)).toEqual({ status: 'empty' });
    const errors: string[] = [];
    const doc = fixtureDoc();
    const autosave = new Autosave(doc, storage, { delayMs: 10, onError: (m) => errors.push(m) });
    storage.failWrites = true;
    new SetKernelACommand(doc, 0.5).execute();
    vi.advanceTimersByTime(10);
    expect(errors).toEqual(['autosave failed: QuotaExceededError']);
    autosave.dispose();
  });
});
