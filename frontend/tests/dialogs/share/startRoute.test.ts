import { describe, expect, it } from 'vitest';
import { parseStartRoute } from '../../../src/dialogs/share/startRoute';

const at = (pathname: string, search = '', hash = '') =>
  parseStartRoute({ pathname, search, hash });

describe('parseStartRoute', () => {
  it('opens a shared preset from /p/<id>, with the version from ?v= or /v/<n>', () => {
    expect(at('/p/abc_D-9')).toEqual({ kind: 'preset', id: 'abc_D-9', version: null });
    expect(at('/p/abc/', '?v=3')).toEqual({ kind: 'preset', id: 'abc', version: 3 });
    expect(at('/p/abc/v/2', '?v=5')).toEqual({ kind: 'preset', id: 'abc', version: 2 });
  });

  it('ignores versions that are not positive whole numbers', () => {
    expect(at('/p/abc', '?v=0')).toEqual({ kind: 'preset', id: 'abc', version: null });
    expect(at('/p/abc', '?v=1.5')).toEqual({ kind: 'preset', id: 'abc', version: null });
  });

  it('opens a scene carried in the fragment, and nothing otherwise', () => {
    expect(at('/', '', '#s=1.abc')).toEqual({ kind: 'sceneLink', payload: '1.abc' });
    expect(at('/')).toEqual({ kind: 'none' });
    expect(at('/p/has space')).toEqual({ kind: 'none' });
    expect(at('/gallery', '?v=2')).toEqual({ kind: 'none' });
  });
});
