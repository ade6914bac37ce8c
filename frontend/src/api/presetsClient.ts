/**
 * Typed client of the preset library (`/api/presets`) and the built-in gallery (`/api/gallery`).
 * Scenes come back as `unknown`: callers check them (dialogs/files/sceneFile.ts,
 * checkSceneDocument) before use.
 */
import type { JetfieldScene } from '../model/generated/scene';
import {
  type ClientOptions,
  expectShape,
  type FetchLike,
  jsonInit,
  readJson,
  resolveOptions,
  send,
} from './http';

export interface PresetSummary {
  readonly id: string;
  readonly name: string;
  readonly description: string;
  readonly author: string;
  readonly tags: readonly string[];
  readonly createdAt: string;
  readonly updatedAt: string;
  readonly currentVersion: number;
  /** Editor page of the preset, `/p/<id>`. */
  readonly shareUrl: string;
  readonly thumbnailUrl: string | null;
}

export interface PresetVersionSummary {
  readonly version: number;
  readonly schemaVersion: number;
  readonly createdAt: string;
  /** Editor page of exactly this version, `/p/<id>?v=<n>`. */
  readonly shareUrl: string;
  readonly thumbnailUrl: string | null;
}

export interface PresetVersion extends PresetVersionSummary {
  /** The scene, migrated by the server to the current schemaVersion (unchecked here). */
  readonly scene: unknown;
  readonly migratedFrom: number | null;
}

/** A preset with one of its versions. */
export interface Preset extends PresetSummary {
  readonly version: PresetVersion;
}

export interface PresetPage {
  readonly items: readonly PresetSummary[];
  readonly total: number;
  readonly limit: number;
  readonly offset: number;
}

export interface GalleryItem {
  readonly slug: string;
  readonly name: string;
  readonly description: string;
  readonly dim: number;
  readonly tags: readonly string[];
  readonly sceneUrl: string;
  readonly thumbnailUrl: string;
}

export interface GalleryScene extends GalleryItem {
  readonly scene: unknown;
}

export interface PresetCreate {
  name: string;
  description?: string;
  author?: string;
  tags?: string[];
  scene: JetfieldScene;
  /** PNG data URL, or null for none. */
  thumbnail?: string | null;
}

export interface PresetUpdate {
  name?: string;
  description?: string;
  tags?: string[];
}

export interface PresetDuplicate {
  name?: string;
  version?: number;
  author?: string;
}

export type PresetSort = 'updated' | 'created' | 'name';

export interface PresetSearch {
  /** Part of the name (case-insensitive). */
  q?: string;
  tag?: string;
  sort?: PresetSort;
  order?: 'asc' | 'desc';
  limit?: number;
  offset?: number;
}

const SUMMARY = {
  id: 'string',
  name: 'string',
  description: 'string',
  author: 'string',
  tags: 'array',
  createdAt: 'string',
  updatedAt: 'string',
  currentVersion: 'number',
  shareUrl: 'string',
  thumbnailUrl: 'string?',
} as const;
const VERSION_SUMMARY = {
  version: 'number',
  schemaVersion: 'number',
  createdAt: 'string',
  shareUrl: 'string',
  thumbnailUrl: 'string?',
} as const;
const GALLERY_ITEM = {
  slug: 'string',
  name: 'string',
  description: 'string',
  dim: 'number',
  tags: 'array',
  sceneUrl: 'string',
  thumbnailUrl: 'string',
} as const;

function summary(value: unknown): PresetSummary {
  return expectShape<PresetSummary>(value, SUMMARY, 'preset');
}

function preset(value: unknown): Preset {
  const p = expectShape<Preset>(value, { ...SUMMARY, version: 'object' }, 'preset');
  expectShape(
    p.version,
    { ...VERSION_SUMMARY, scene: 'object', migratedFrom: 'number?' },
    'preset.version',
  );
  return p;
}

function items<T>(value: unknown, one: (item: unknown) => T, what: string): T[] {
  const body = expectShape<{ items: unknown[] }>(value, { items: 'array' }, what);
  return body.items.map(one);
}

const segment = (value: string) => encodeURIComponent(value);

/** The library and gallery endpoints; every failure is an ApiError with the server's message. */
export class PresetsClient {
  private readonly baseUrl: string;
  private readonly fetchImpl: FetchLike;

  constructor(options: ClientOptions = {}) {
    ({ baseUrl: this.baseUrl, fetch: this.fetchImpl } = resolveOptions(options));
  }

  /** One page of presets matching `search` (newest update first by default). */
  async list(search: PresetSearch = {}): Promise<PresetPage> {
    const params = new URLSearchParams();
    for (const [key, value] of Object.entries(search)) {
      if (value !== undefined && value !== '') params.set(key, String(value));
    }
    const query = params.toString();
    const body = await this.json(`/api/presets${query ? `?${query}` : ''}`);
    const page = expectShape<PresetPage>(
      body,
      { items: 'array', total: 'number', limit: 'number', offset: 'number' },
      'page',
    );
    return { ...page, items: page.items.map(summary) };
  }

  /** The preset with its latest version, or with version `version`. */
  async get(id: string, version?: number | null): Promise<Preset> {
    const path =
      version == null
        ? `/api/presets/${segment(id)}`
        : `/api/presets/${segment(id)}/versions/${version}`;
    return preset(await this.json(path));
  }

  async create(body: PresetCreate): Promise<Preset> {
    return preset(await this.json('/api/presets', jsonInit('POST', body)));
  }

  /** Rename, or change the description or tags (not a new version). */
  async update(id: string, patch: PresetUpdate): Promise<PresetSummary> {
    return summary(await this.json(`/api/presets/${segment(id)}`, jsonInit('PATCH', patch)));
  }

  async remove(id: string): Promise<void> {
    await send(this.fetchImpl, `${this.baseUrl}/api/presets/${segment(id)}`, { method: 'DELETE' });
  }

  /** Copy a version (default the latest) into a new preset with a new id. */
  async duplicate(id: string, body: PresetDuplicate = {}): Promise<Preset> {
    return preset(await this.json(`/api/presets/${segment(id)}/duplicate`, jsonInit('POST', body)));
  }

  /** Every version, oldest first. */
  async versions(id: string): Promise<PresetVersionSummary[]> {
    const body = await this.json(`/api/presets/${segment(id)}/versions`);
    return items(
      body,
      (v) => expectShape<PresetVersionSummary>(v, VERSION_SUMMARY, 'version'),
      'versions',
    );
  }

  /** Save `scene` as the preset's next version. */
  async addVersion(
    id: string,
    scene: JetfieldScene,
    thumbnail: string | null = null,
  ): Promise<Preset> {
    return preset(
      await this.json(
        `/api/presets/${segment(id)}/versions`,
        jsonInit('POST', { scene, thumbnail }),
      ),
    );
  }

  /** The built-in presets, sorted by name. */
  async gallery(): Promise<GalleryItem[]> {
    return items(
      await this.json('/api/gallery'),
      (g) => expectShape<GalleryItem>(g, GALLERY_ITEM, 'gallery item'),
      'gallery',
    );
  }

  async galleryScene(slug: string): Promise<GalleryScene> {
    return expectShape<GalleryScene>(
      await this.json(`/api/gallery/${segment(slug)}`),
      { ...GALLERY_ITEM, scene: 'object' },
      'gallery item',
    );
  }

  private async json(path: string, init: RequestInit = { method: 'GET' }): Promise<unknown> {
    return readJson(await send(this.fetchImpl, this.baseUrl + path, init));
  }
}
