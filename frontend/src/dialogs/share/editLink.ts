/**
 * Edit links: `/p/<id>#edit=<token>` hands a preset's edit token to another browser. The token
 * rides in the fragment, which browsers never send to the server (nor in a Referer); opening the
 * link stores the token in this browser (presetsTokens.ts) and takes the fragment out of the
 * address bar and the history entry, so it is not left on screen or in a bookmark.
 */
import { EDIT_TOKEN, type EditTokens } from '../../api/presetsTokens';
import { absoluteUrl } from './shareUrl';
import { type LocationLike, sharedPresetId } from './startRoute';

const EDIT_FRAGMENT = /^#edit=(.*)$/;

export interface HistoryLike {
  readonly state: unknown;
  replaceState(data: unknown, unused: string, url?: string | URL | null): void;
}

/** The edit link of a preset: its share link (`/p/<id>`) with the token in the fragment. */
export function editLink(origin: string, shareUrl: string, token: string): string {
  const url = new URL(absoluteUrl(origin, shareUrl));
  url.search = '';
  url.hash = `edit=${token}`;
  return url.toString();
}

/** The token of an `#edit=<token>` fragment, or null (no such fragment, or not a token). */
export function editTokenFromHash(hash: string): string | null {
  const match = EDIT_FRAGMENT.exec(hash);
  return match !== null && EDIT_TOKEN.test(match[1]) ? match[1] : null;
}

/**
 * When the page is an edit link, keep its token for the preset and clear the fragment. Returns
 * the id of the preset it opened for editing, or null. A malformed `#edit=` fragment is cleared
 * too, and stores nothing.
 */
export function claimEditLink(
  location: LocationLike,
  history: HistoryLike,
  tokens: EditTokens,
): string | null {
  if (!EDIT_FRAGMENT.test(location.hash)) return null;
  const id = sharedPresetId(location.pathname);
  const token = editTokenFromHash(location.hash);
  history.replaceState(history.state, '', location.pathname + location.search);
  if (id === null || token === null) return null;
  tokens.set(id, token);
  return id;
}
