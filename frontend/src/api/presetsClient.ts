/**
 * Typed client of the preset library (`/api/presets`) and the built-in gallery (`/api/gallery`).
 * Scenes come back as `unknown`: callers check them (dialogs/files/sceneFile.ts,
 * checkSceneDocument) before use.
 *
 * Ownership: saving and duplicating answer the new preset's edit token, which the client keeps
 * (presetsTokens.ts) and sends as `Authorization: Bearer` with every change of that preset;
 * `owned` lists the presets whose tokens this browser holds, `list` the team library.
 */
import type { JetfieldScene } from '../model/generated/scene';
import { ApiError } from './errors';
import { type EditTokens, pageTokens } from './presetsTokens';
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
  /** Listed in the team library. */
  readonly published: boolean;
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

/** Options of the client: where the server is, and where this browser keeps its edit tokens. */
export interface PresetsClientOptions extends ClientOptions {
  tokens?: EditTokens;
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
  /** List it in the team library at once. */
  published?: boolean;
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
  published: 'boolean',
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

function page(value: unknown): PresetPage {
  const body = expectShape<PresetPage>(
    value,
    { items: 'array', total: 'number', limit: 'number', offset: 'number' },
    'page',
  );
  return { ...body, items: body.items.map(summary) };
}

function queryString(search: PresetSearch): string {
  const params = new URLSearchParams();
  for (const [key, value] of Object.entries(search)) {
    if (value !== undefined && value !== '') params.set(key, String(value));
  }
  const query = params.toString();
  return query ? `?${query}` : '';
}

const segment = (value: string) => encodeURIComponent(value);

/** The library and gallery endpoints; every failure is an ApiError with the server's message. */
export class PresetsClient {
  /** The edit tokens this browser holds (shared with the share dialog's edit links). */
  readonly tokens: EditTokens;
  private readonly baseUrl: string;
  private readonly fetchImpl: FetchLike;

  constructor(options: PresetsClientOptions = {}) {
    ({ baseUrl: this.baseUrl, fetch: this.fetchImpl } = resolveOptions(options));
    this.tokens = options.tokens ?? pageTokens();
  }

  /** One page of the team library (published presets) matching `search`, newest first. */
  async list(search: PresetSearch = {}): Promise<PresetPage> {
    return page(await this.json(`/api/presets${queryString(search)}`));
  }

  /**
   * One page of the presets whose edit tokens this browser holds, published or not. The tokens
   * travel in the body (never in a URL); those the server finds no preset for are forgotten.
   */
  async owned(search: PresetSearch = {}): Promise<PresetPage> {
    const tokens = this.tokens.all();
    if (Object.keys(tokens).length === 0)
      return { items: [], total: 0, limit: search.limit ?? 20, offset: search.offset ?? 0 };
    const body = await this.json(
      `/api/presets/owned${queryString(search)}`,
      jsonInit('POST', { tokens }),
    );
    const unmatched = expectShape<{ unmatched: unknown[] }>(
      body,
      { unmatched: 'array' },
      'owned presets',
    ).unmatched;
    for (const id of unmatched) if (typeof id === 'string') this.tokens.forget(id);
    return page(body);
  }

  /** Whether this browser holds the edit token of preset `id`. */
  canEdit(id: string): boolean {
    return this.tokens.has(id);
  }

  /** The preset with its latest version, or with version `version`. */
  async get(id: string, version?: number | null): Promise<Preset> {
    const path =
      version == null
        ? `/api/presets/${segment(id)}`
        : `/api/presets/${segment(id)}/versions/${version}`;
    return preset(await this.json(path));
  }

  /** Save a new preset; this browser keeps its edit token. */
  async create(body: PresetCreate): Promise<Preset> {
    return this.keepToken(await this.json('/api/presets', jsonInit('POST', body)));
  }

  /** Rename, or change the description or tags (not a new version). */
  async update(id: string, patch: PresetUpdate): Promise<PresetSummary> {
    return summary(
      await this.json(`/api/presets/${segment(id)}`, this.authorized(id, jsonInit('PATCH', patch))),
    );
  }

  /** Put the preset in the team library, or take it out. */
  async setPublished(id: string, published: boolean): Promise<PresetSummary> {
    const init = this.authorized(id, jsonInit('PUT', { published }));
    return summary(await this.json(`/api/presets/${segment(id)}/published`, init));
  }

  /** Delete the preset; its edit token is forgotten (also when it was already gone). */
  async remove(id: string): Promise<void> {
    const url = `${this.baseUrl}/api/presets/${segment(id)}`;
    try {
      await send(this.fetchImpl, url, this.authorized(id, { method: 'DELETE' }));
    } catch (error) {
      if (error instanceof ApiError && error.status === 404) this.tokens.forget(id);
      throw error;
    }
    this.tokens.forget(id);
  }

  /** Copy a version (default the latest) into a new preset of this browser, with a new id. */
  async duplicate(id: string, body: PresetDuplicate = {}): Promise<Preset> {
    const path = `/api/presets/${segment(id)}/duplicate`;
    return this.keepToken(await this.json(path, jsonInit('POST', body)));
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
        this.authorized(id, jsonInit('POST', { scene, thumbnail })),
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

  /** `init` with the preset's edit token; without one the server answers 401, naming it. */
  private authorized(id: string, init: RequestInit): RequestInit {
    const token = this.tokens.get(id);
    if (token === null) return init;
    return { ...init, headers: { ...(init.headers ?? {}), Authorization: `Bearer ${token}` } };
  }

  /** A just-made preset: keep its edit token (answered this once) and return the preset. */
  private keepToken(value: unknown): Preset {
    const { editToken, ...rest } = expectShape<{ editToken?: unknown }>(value, {}, 'preset');
    const made = preset(rest);
    if (typeof editToken === 'string') this.tokens.set(made.id, editToken);
    return made;
  }
}
