import { describe, expect, it, vi } from 'vitest';
import { EditTokens } from '../../../src/api/presetsTokens';
import { claimEditLink, editLink, editTokenFromHash } from '../../../src/dialogs/share/editLink';

const TOKEN = 'kq3vYkE7m7hF1XUO0n0Yp0v0u5C1Xk2bqK0oXn5zq7A';

function history() {
  return { state: { kept: true }, replaceState: vi.fn() };
}

describe('edit links', () => {
  it('carry the token in the fragment of the share link of the latest version', () => {
    expect(editLink('http://jet.test', '/p/abc_D-9', TOKEN)).toBe(
      `http://jet.test/p/abc_D-9#edit=${TOKEN}`,
    );
    expect(editLink('http://jet.test', '/p/abc?v=2', TOKEN)).toBe(
      `http://jet.test/p/abc#edit=${TOKEN}`,
    );
  });

  it('read a token from #edit= only when it has the shape of one', () => {
    expect(editTokenFromHash(`#edit=${TOKEN}`)).toBe(TOKEN);
    expect(editTokenFromHash('#edit=short')).toBeNull();
    expect(editTokenFromHash(`#edit=${TOKEN}&x=1`)).toBeNull();
    expect(editTokenFromHash(`#s=1.${TOKEN}`)).toBeNull();
    expect(editTokenFromHash('')).toBeNull();
  });

  it('opened, keep the token for the preset and take the fragment out of the address', () => {
    const tokens = new EditTokens(null);
    const h = history();
    const location = { pathname: '/p/abc_D-9', search: '?v=3', hash: `#edit=${TOKEN}` };
    expect(claimEditLink(location, h, tokens)).toBe('abc_D-9');
    expect(tokens.get('abc_D-9')).toBe(TOKEN);
    expect(h.replaceState).toHaveBeenCalledWith({ kept: true }, '', '/p/abc_D-9?v=3');
  });

  it('clear a malformed #edit= fragment or one off a share path, keeping nothing', () => {
    const tokens = new EditTokens(null);
    for (const location of [
      { pathname: '/p/abc', search: '', hash: '#edit=<script>' },
      { pathname: '/', search: '', hash: `#edit=${TOKEN}` },
      { pathname: '/p/has space', search: '', hash: `#edit=${TOKEN}` },
    ]) {
      const h = history();
      expect(claimEditLink(location, h, tokens)).toBeNull();
      expect(h.replaceState).toHaveBeenCalledWith({ kept: true }, '', location.pathname);
    }
    expect(tokens.all()).toEqual({});
    const untouched = history();
    const plain = { pathname: '/p/abc', search: '', hash: '#s=1.abc' };
    expect(claimEditLink(plain, untouched, tokens)).toBeNull();
    expect(untouched.replaceState).not.toHaveBeenCalled();
  });
});
