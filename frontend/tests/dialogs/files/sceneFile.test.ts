import { describe, expect, it } from 'vitest';
import {
  checkSceneDocument,
  parseSceneFile,
  readSceneFile,
  sceneFileName,
  sceneFileText,
  sceneWithMetadata,
} from '../../../src/dialogs/files/sceneFile';
import { scene3d, VECTOR_SCENE } from '../fixtures';

const text = (value: unknown) => JSON.stringify(value);

describe('scene file import checks', () => {
  it('accepts a valid scene and returns it unchanged', () => {
    expect(parseSceneFile(text(VECTOR_SCENE), 'a.jetfield.json')).toEqual({
      ok: true,
      scene: VECTOR_SCENE,
    });
  });

  it('names the file and says when it is not JSON', () => {
    const result = parseSceneFile('{"schemaVersion": 1,', 'broken.jetfield.json');
    expect(result.ok).toBe(false);
    if (!result.ok)
      expect(result.message).toMatch(/^broken\.jetfield\.json was not opened: it is not JSON \(/);
  });

  it(
    'reports the JSON pointer of the first schema error (a missing property at its own ' + 'path)',
    () => {
      const bad = {
        ...VECTOR_SCENE,
        particles: [{ position: [0, 0], order: 0, momentum: [1, 0] }],
      };
      expect(parseSceneFile(text(bad), 'p.json')).toEqual({
        ok: false,
        message: 'p.json was not opened: sigma is required at /particles/0/sigma',
      });
    },
  );

  it('counts further errors and reports semantic errors with their path', () => {
    const wrongDim = {
      ...VECTOR_SCENE,
      particles: [{ position: [0, 0, 0], sigma: 0.3, order: 0, momentum: [1, 0] }],
    };
    const result = parseSceneFile(text(wrongDim), 'd.json');
    expect(result.ok).toBe(false);
    if (!result.ok)
      expect(result.message).toBe(
        'd.json was not opened: [0,0,0] has 3 numbers; a 2D scene needs 2 at /particles/0/position',
      );
    const flipped = { ...VECTOR_SCENE, bounds: { min: [1, -1], max: [-1, 1] } };
    const second = parseSceneFile(text(flipped), 'b.json');
    expect(second.ok).toBe(false);
    if (!second.ok)
      expect(second.message).toBe(
        'b.json was not opened: max -1 is not greater than min 1 on axis 0 at /bounds/max/0',
      );
  });

  it('refuses a newer schemaVersion with a message saying so', () => {
    expect(checkSceneDocument({ ...VECTOR_SCENE, schemaVersion: 2 })).toEqual({
      ok: false,
      message: 'schemaVersion 2 is newer than this Jetfield supports (1)',
    });
  });

  it('refuses documents that are not objects', () => {
    for (const value of [null, [], 3, 'scene']) {
      expect(checkSceneDocument(value).ok).toBe(false);
    }
  });

  it('reads File objects and refuses oversized ones without parsing', async () => {
    const good = new File([text(VECTOR_SCENE)], 'g.jetfield.json');
    expect(await readSceneFile(good)).toEqual({ ok: true, scene: VECTOR_SCENE });
    const huge = new File(['x'.repeat(16_000_001)], 'huge.json');
    expect(await readSceneFile(huge)).toEqual({
      ok: false,
      message: 'huge.json was not opened: it is 16000001 bytes, the limit is 16000000',
    });
  });
});

describe('scene file export', () => {
  it('writes the preset metadata into the scene and the text parses back to a valid scene', () => {
    const withMeta = sceneWithMetadata(scene3d(), {
      name: 'Tornado',
      description: 'for shot 12',
      author: 'Ana',
      tags: ['wind'],
    });
    expect(withMeta).toMatchObject({
      name: 'Tornado',
      description: 'for shot 12',
      meta: { author: 'Ana', tags: ['wind'] },
    });
    const back = parseSceneFile(sceneFileText(withMeta), 'x');
    expect(back).toEqual({ ok: true, scene: withMeta });
    expect(sceneWithMetadata(VECTOR_SCENE)).toEqual(VECTOR_SCENE);
  });

  it('makes a safe file name ending in .jetfield.json', () => {
    expect(sceneFileName('Tornado for shot 12')).toBe('Tornado-for-shot-12.jetfield.json');
    expect(sceneFileName('<script>alert(1)</script>')).toBe('script-alert-1-script.jetfield.json');
    expect(sceneFileName(undefined)).toBe('scene.jetfield.json');
    expect(sceneFileName('../../etc')).toBe('etc.jetfield.json');
  });
});
