import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { generateSceneTypes, OUTPUT_PATH } from '../../../scripts/gen-types.mjs';

describe('frontend/src/model/generated/scene.ts', () => {
  it('is what scripts/gen-types.mjs generates from shared/schema/scene.schema.json ' +
      'now', async () => {
    const fresh = await generateSceneTypes();
    const committed = readFileSync(OUTPUT_PATH, 'utf8');
    // a stale file: run `node scripts/gen-types.mjs`
    expect(committed).toBe(fresh);
  }, 15000);

  it('types elements as a union discriminated by type, and profiles as number or ' +
      'object', async () => {
    const source = await generateSceneTypes();
    expect(source).toContain(
      'export type Element = CurveElement | CircleElement | HelixElement | GridElement | ' +
        'PoissonDiskElement;',
    );
    expect(source).toMatch(/export type Size1 = PositiveProfileVarying \| PositiveNumber;/);
  }, 15000);
});
