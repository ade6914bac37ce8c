import { describe, expect, it } from 'vitest';
import type { StorageLike } from '../../src/model/autosave';
import {
  DEFAULT_FLOW_VIEW,
  FLOW_VIEW_KEY,
  FlowViewSettings,
} from '../../src/model/flowViewSettings';

class MemoryStorage implements StorageLike {
  readonly items = new Map<string, string>();
  getItem(key: string) {
    return this.items.get(key) ?? null;
  }
  setItem(key: string, value: string) {
    this.items.set(key, value);
  }
  removeItem(key: string) {
    this.items.delete(key);
  }
}

describe('FlowViewSettings', () => {
  it('starts at the defaults, remembers changes and reads them back', () => {
    const storage = new MemoryStorage();
    const settings = new FlowViewSettings(storage);
    expect(settings.state).toEqual(DEFAULT_FLOW_VIEW);
    const seen: unknown[] = [];
    settings.events.on('changed', (state) => seen.push(state));
    settings.set({ coloring: 'vorticity', slice: 'divergence', animate: false });
    settings.set({ coloring: 'vorticity' }); // no change: no event
    expect(seen).toHaveLength(1);
    const again = new FlowViewSettings(storage);
    expect(again.state).toMatchObject({
      coloring: 'vorticity',
      slice: 'divergence',
      animate: false,
    });
  });

  it('falls back to the default for each stored value it does not understand', () => {
    const storage = new MemoryStorage();
    storage.setItem(FLOW_VIEW_KEY, JSON.stringify({ coloring: 'rainbow', trails: false }));
    expect(new FlowViewSettings(storage).state).toEqual({ ...DEFAULT_FLOW_VIEW, trails: false });
    storage.setItem(FLOW_VIEW_KEY, '{not json');
    expect(new FlowViewSettings(storage).state).toEqual(DEFAULT_FLOW_VIEW);
  });

  it('refuses a value of the wrong kind, naming the setting and the value', () => {
    const settings = new FlowViewSettings(null);
    expect(() => settings.set({ slice: 'pressure' as never })).toThrow(
      'flow view slice cannot be "pressure"',
    );
    expect(settings.state).toEqual(DEFAULT_FLOW_VIEW);
  });
});
