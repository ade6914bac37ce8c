/**
 * View settings that belong to the user, not to the scene (they survive New scene and reload):
 * the interactive resolution. Kept in a Storage-like store under one key as JSON; a stored value
 * that is not understood falls back to the default (it is a preference, not data to protect).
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

export function isInteractiveResolution(value: unknown): value is InteractiveResolution {
  return (
    typeof value === 'string' && (INTERACTIVE_RESOLUTIONS as readonly string[]).includes(value)
  );
}

export interface ViewSettingsEvents {
  changed: { interactiveResolution: InteractiveResolution };
}

export class ViewSettings {
  readonly events = new Emitter<ViewSettingsEvents>();
  private resolution: InteractiveResolution = DEFAULT_INTERACTIVE_RESOLUTION;

  constructor(
    private readonly storage: StorageLike | null,
    private readonly key: string = VIEW_SETTINGS_KEY,
  ) {
    const stored = this.read();
    if (isInteractiveResolution(stored?.interactiveResolution))
      this.resolution = stored.interactiveResolution;
  }

  get interactiveResolution(): InteractiveResolution {
    return this.resolution;
  }

  setInteractiveResolution(value: InteractiveResolution): void {
    if (!isInteractiveResolution(value))
      throw new RangeError(
        `interactive resolution must be one of ${INTERACTIVE_RESOLUTIONS.join(', ')}, got ` +
          `${JSON.stringify(value)}`,
      );
    if (value === this.resolution) return;
    this.resolution = value;
    this.write();
    this.events.emit('changed', { interactiveResolution: value });
  }

  private read(): { interactiveResolution?: unknown } | null {
    try {
      const text = this.storage?.getItem(this.key);
      const value: unknown = text ? JSON.parse(text) : null;
      return value && typeof value === 'object'
        ? (value as { interactiveResolution?: unknown })
        : null;
    } catch {
      return null; // unreadable or not JSON: defaults
    }
  }

  private write(): void {
    try {
      this.storage?.setItem(this.key, JSON.stringify({ interactiveResolution: this.resolution }));
    } catch {
      // storage full or blocked: the setting still applies for this page
    }
  }
}
