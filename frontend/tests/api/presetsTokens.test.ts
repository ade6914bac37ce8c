import { describe, expect, it } from 'vitest';
import {
  EditTokens,
  MAX_OWNED_TOKENS,
  type StorageLike,
  TOKENS_KEY,
} from '../../src/api/presetsTokens';

const token = (n: number) => `token-${String(n).padStart(4, '0')}-${'x'.repeat(32)}`;

function memoryStorage(): StorageLike & { readonly map: Map<string, string> } {
  const map = new Map<string, string>();
  return {
    map,
    getItem: (key) => map.get(key) ?? null,
    setItem: (key, value) => void map.set(key, value),
    removeItem: (key) => void map.delete(key),
  };
}

describe('EditTokens', () => {
  it('keeps tokens by preset id in one storage entry, across instances', () => {
    const storage = memoryStorage();
    const tokens = new EditTokens(storage);
    tokens.set('a', token(1));
    tokens.set('b', token(2));
    expect(JSON.parse(storage.map.get(TOKENS_KEY)!)).toEqual({ a: token(1), b: token(2) });
    const later = new EditTokens(storage);
    expect([later.get('a'), later.has('b'), later.get('c')]).toEqual([token(1), true, null]);
    later.forget('a');
    expect(tokens.all()).toEqual({ b: token(2) });
  });

  it('refuses strings that are no token, and ignores damaged storage', () => {
    const storage = memoryStorage();
    const tokens = new EditTokens(storage);
    tokens.set('a', 'short');
    tokens.set('b', `${'x'.repeat(20)}<script>`);
    expect(tokens.all()).toEqual({});
    storage.map.set(TOKENS_KEY, '{not json');
    expect(tokens.get('a')).toBeNull();
    storage.map.set(TOKENS_KEY, JSON.stringify({ a: token(1), b: 7, c: 'bad token!' }));
    expect(tokens.all()).toEqual({ a: token(1) });
    storage.map.set(TOKENS_KEY, JSON.stringify([token(1)]));
    expect(tokens.all()).toEqual({});
    expect(tokens.get('constructor')).toBeNull(); // no inherited properties
  });

  it('answers the newest tokens when there are more than a query may show', () => {
    const tokens = new EditTokens(memoryStorage());
    for (let n = 0; n < MAX_OWNED_TOKENS + 3; n++) tokens.set(`id${n}`, token(n));
    tokens.set('id0', token(0)); // saved again: now the newest
    const shown = Object.keys(tokens.all());
    expect(shown).toHaveLength(MAX_OWNED_TOKENS);
    expect(shown.at(-1)).toBe('id0');
    expect(shown).not.toContain('id1');
    expect(Object.keys(tokens.all(2))).toEqual([`id${MAX_OWNED_TOKENS + 2}`, 'id0']);
  });

  it('keeps tokens in memory when there is no storage or it refuses to write', () => {
    const none = new EditTokens(null);
    none.set('a', token(1));
    expect(none.get('a')).toBe(token(1));
    const full: StorageLike = {
      getItem: () => null,
      setItem: () => {
        throw new DOMException('quota', 'QuotaExceededError');
      },
      removeItem: () => undefined,
    };
    const tokens = new EditTokens(full);
    tokens.set('a', token(1));
    tokens.set('b', token(2));
    expect(tokens.all()).toEqual({ a: token(1), b: token(2) });
  });
});
