/**
 * View settings that belong to the user, not to the scene (they survive New scene and reload):
 * the interactive resolution and which particle glyphs are drawn. Kept in a Storage-like store
 * under one key as JSON; a stored value that is not understood falls back to the default (it is
 * a preference, not data to protect).
 */
import type { StorageLike } from './autosave';
import { Emitter } from './emitter';

export const VIEW_SETTINGS_KEY = 'jetfield.view';

/**
 * Drawing-buffer resolution while dragging or moving the camera (see
 * view/interactiveResolution.ts).
 */
export const INTERACTIVE_RESOLUTIONS = ['auto', 'full', '1/2', '1/4'] as const;
export type InteractiveResolution = (typeof INTERACTIVE_RESOLUTIONS)[number];
export const DEFAULT_INTERACTIVE_RESOLUTION: InteractiveResolution = 'auto';

/** The particle glyphs that can be hidden, each on its own (the scene panel's toggles). */
export const GLYPH_KINDS = ['dots', 'sigma', 'arrows', 'frames'] as const;
export type GlyphKind = (typeof GLYPH_KINDS)[number];
export type GlyphVisibility = Readonly<Record<GlyphKind, boolean>>;
/** Frames are off by default (they are for checking a generator), the rest on. */
export const DEFAULT_GLYPHS: GlyphVisibility = {
  dots: true,
  sigma: true,
  arrows: true,
  frames: false,
};

export function isInteractiveResolution(value: unknown): value is InteractiveResolution {
  return (
    typeof value === 'string' && (INTERACTIVE_RESOLUTIONS as readonly string[]).includes(value)
  );
}

export interface ViewSettingsEvents {
  changed: { interactiveResolution: InteractiveResolution; glyphs: GlyphVisibility };
}

interface Stored {
  interactiveResolution?: unknown;
  glyphs?: unknown;
}

/** The stored glyph toggles: each known boolean kept, anything else the default. */
function readGlyphs(value: unknown): GlyphVisibility {
  const out = { ...DEFAULT_GLYPHS };
  if (!value || typeof value !== 'object') return out;
  for (const kind of GLYPH_KINDS) {
    const shown = (value as Record<string, unknown>)[kind];
    if (typeof shown === 'boolean') out[kind] = shown;
  }
  return out;
}

export class ViewSettings {
  readonly events = new Emitter<ViewSettingsEvents>();
  private resolution: InteractiveResolution = DEFAULT_INTERACTIVE_RESOLUTION;
  private shown: GlyphVisibility;

  constructor(
    private readonly storage: StorageLike | null,
    private readonly key: string = VIEW_SETTINGS_KEY,
  ) {
    const stored = this.read();
    if (isInteractiveResolution(stored?.interactiveResolution))
      this.resolution = stored.interactiveResolution;
    this.shown = readGlyphs(stored?.glyphs);
  }

  get interactiveResolution(): InteractiveResolution {
    return this.resolution;
  }

  get glyphs(): GlyphVisibility {
    return this.shown;
  }

  setInteractiveResolution(value: InteractiveResolution): void {
    if (!isInteractiveResolution(value))
      throw new RangeError(
        `interactive resolution must be one of ${INTERACTIVE_RESOLUTIONS.join(', ')}, got ` +
          `${JSON.stringify(value)}`,
      );
    if (value === this.resolution) return;
    this.resolution = value;
    this.changed();
  }

  /** Show or hide one kind of glyph. */
  setGlyph(kind: GlyphKind, shown: boolean): void {
    if (!(GLYPH_KINDS as readonly string[]).includes(kind))
      throw new RangeError(
        `glyph must be one of ${GLYPH_KINDS.join(', ')}, got ${JSON.stringify(kind)}`,
      );
    if (this.shown[kind] === shown) return;
    this.shown = { ...this.shown, [kind]: shown };
    this.changed();
  }

  private changed(): void {
    this.write();
    this.events.emit('changed', { interactiveResolution: this.resolution, glyphs: this.shown });
  }

  private read(): Stored | null {
    try {
      const text = this.storage?.getItem(this.key);
      const value: unknown = text ? JSON.parse(text) : null;
      return value && typeof value === 'object' ? (value as Stored) : null;
    } catch {
      return null; // unreadable or not JSON: defaults
    }
  }

  private write(): void {
    try {
      this.storage?.setItem(
        this.key,
        JSON.stringify({ interactiveResolution: this.resolution, glyphs: this.shown }),
      );
    } catch {
      // storage full or blocked: the setting still applies for this page
    }
  }
}
