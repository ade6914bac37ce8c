/**
 * What the page's URL asks to open at start: a shared library preset (`/p/<id>`, `/p/<id>?v=<n>`
 * or `/p/<id>/v/<n>`), a scene carried in the fragment (`#s=...`, shared/schema/share-url.md),
 * or nothing.
 */
import { payloadFromHash } from './shareUrl';

export type StartRoute =
  | { readonly kind: 'preset'; readonly id: string; readonly version: number | null }
  | { readonly kind: 'sceneLink'; readonly payload: string }
  | { readonly kind: 'none' };

export interface LocationLike {
  readonly pathname: string;
  readonly search: string;
  readonly hash: string;
}

const SHARE_PATH = /^\/p\/([A-Za-z0-9_-]{1,40})(?:\/v\/(\d+))?\/?$/;

/** The preset id of a share path (`/p/<id>`, `/p/<id>/v/<n>`), or null for any other path. */
export function sharedPresetId(pathname: string): string | null {
  return SHARE_PATH.exec(pathname)?.[1] ?? null;
}

function positiveInt(text: string | null | undefined): number | null {
  if (text === null || text === undefined || !/^\d+$/.test(text)) return null;
  const n = Number(text);
  return n >= 1 ? n : null;
}

export function parseStartRoute(location: LocationLike): StartRoute {
  const match = SHARE_PATH.exec(location.pathname);
  if (match !== null) {
    const version =
      positiveInt(match[2]) ?? positiveInt(new URLSearchParams(location.search).get('v'));
    return { kind: 'preset', id: match[1], version };
  }
  const payload = payloadFromHash(location.hash);
  return payload === null ? { kind: 'none' } : { kind: 'sceneLink', payload };
}
