import { describe, expect, it } from 'vitest';
import type { StorageLike } from '../../src/model/autosave';
import {
  DEFAULT_GLYPHS,
  DEFAULT_INTERACTIVE_RESOLUTION,
  VIEW_SETTINGS_KEY,
  ViewSettings,
} from '../../src/model/viewSettings';

class MemoryStorage implements StorageLike {
  readonly items = new Map<string, string>();
  failWrites = false;
  getItem(key: string): string | null {
    return this.items.get(key) ?? null;
  }
  setItem(key: string, value: string): void {
    if (this.failWrites) throw new Error('QuotaExceededError');
    this.items.set(key, value);
  }
  removeItem(key: string): void {
    this.items.delete(key);
  }
}

describe('ViewSettings', () => {
  it('starts at auto with nothing stored', () => {
    expect(DEFAULT_INTERACTIVE_RESOLUTION).toBe('auto');
    expect(new ViewSettings(new MemoryStorage()).interactiveResolution).toBe('auto');
    expect(new ViewSettings(null).interactiveResolution).toBe('auto');
  });

  it('remembers a change for the next page (a new ViewSettings on the same storage)', () => {
    const storage = new MemoryStorage();
    const seen: string[] = [];
    const settings = new ViewSettings(storage);
    settings.events.on('changed', ({ interactiveResolution }) => seen.push(interactiveResolution));
    settings.setInteractiveResolution('1/2');
    settings.setInteractiveResolution('1/2'); // no change: no event
    expect(seen).toEqual(['1/2']);
    expect(JSON.parse(storage.items.get(VIEW_SETTINGS_KEY)!)).toEqual({
      interactiveResolution: '1/2',
      glyphs: DEFAULT_GLYPHS,
    });
    expect(new ViewSettings(storage).interactiveResolution).toBe('1/2');
  });

  it('falls back to the default for stored text it does not understand', () => {
    for (const text of ['not json', '[]', '{"interactiveResolution":"1/3"}', 'null']) {
      const storage = new MemoryStorage();
      storage.items.set(VIEW_SETTINGS_KEY, text);
      expect(new ViewSettings(storage).interactiveResolution).toBe('auto');
    }
  });

  it('refuses an unknown value, naming it and the choices', () => {
    const settings = new ViewSettings(new MemoryStorage());
    expect(() => settings.setInteractiveResolution('half' as never)).toThrow(
      /interactive resolution must be one of auto, full, 1\/2, 1\/4, got "half"/,
    );
    expect(settings.interactiveResolution).toBe('auto');
  });

  it('still applies a change when the storage refuses writes', () => {
    const storage = new MemoryStorage();
    storage.failWrites = true;
    const settings = new ViewSettings(storage);
    settings.setInteractiveResolution('full');
    expect(settings.interactiveResolution).toBe('full');
  });

  it('remembers which glyphs are hidden, each on its own, and keeps unknown stored ones default',
    () => {
      const storage = new MemoryStorage();
      const settings = new ViewSettings(storage);
      expect(settings.glyphs).toEqual({ dots: true, sigma: true, arrows: true, frames: false });
      const seen: boolean[] = [];
      settings.events.on('changed', ({ glyphs }) => seen.push(glyphs.sigma));
      settings.setGlyph('sigma', false);
      settings.setGlyph('sigma', false); // no change: no event
      settings.setGlyph('frames', true);
      expect(seen).toEqual([false, false]);
      const again = new ViewSettings(storage);
      expect(again.glyphs).toEqual({ dots: true, sigma: false, arrows: true, frames: true });
      expect(again.interactiveResolution).toBe('auto');
      storage.items.set(VIEW_SETTINGS_KEY, '{"glyphs":{"dots":"no","arrows":false}}');
      expect(new ViewSettings(storage).glyphs).toEqual({ ...DEFAULT_GLYPHS, arrows: false });
      expect(() => settings.setGlyph('lines' as never, false)).toThrow(/glyph must be one of/);
    });
});
