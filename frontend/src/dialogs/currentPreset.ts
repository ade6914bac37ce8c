/**
 * Which library preset (and version) the open scene came from, shared by the Save, Share and
 * Presets dialogs: "save as new version" and "Share" act on it. Null for a scene that is not in
 * the library (new, from the gallery, imported from a file or a link).
 */
import type { Preset, PresetSummary } from '../api/presetsClient';

export interface PresetRef {
  readonly id: string;
  readonly name: string;
  readonly description: string;
  readonly author: string;
  readonly tags: readonly string[];
  readonly version: number;
  /** `/p/<id>` (the latest version). */
  readonly shareUrl: string;
  /** `/p/<id>?v=<n>` (exactly this version). */
  readonly versionShareUrl: string;
}

export function presetRef(preset: Preset): PresetRef {
  return {
    id: preset.id,
    name: preset.name,
    description: preset.description,
    author: preset.author,
    tags: preset.tags,
    version: preset.version.version,
    shareUrl: preset.shareUrl,
    versionShareUrl: preset.version.shareUrl,
  };
}

export class CurrentPreset {
  private value: PresetRef | null = null;
  private readonly listeners = new Set<(ref: PresetRef | null) => void>();

  get(): PresetRef | null {
    return this.value;
  }

  set(ref: PresetRef | null): void {
    this.value = ref;
    for (const listener of this.listeners) listener(ref);
  }

  /** Keep the metadata in step after a rename (same preset only). */
  renamed(summary: PresetSummary): void {
    if (this.value?.id !== summary.id) return;
    this.set({
      ...this.value,
      name: summary.name,
      description: summary.description,
      tags: summary.tags,
    });
  }

  /** Forget the preset when it was deleted. */
  deleted(id: string): void {
    if (this.value?.id === id) this.set(null);
  }

  onChange(listener: (ref: PresetRef | null) => void): () => void {
    this.listeners.add(listener);
    return () => this.listeners.delete(listener);
  }
}
