import { describe, expect, it } from 'vitest';
import type { ErrorVolume } from '../../../src/api/projectClient';
import {
  blockNote,
  decodeErrorVolume,
  errorVolumeSlice,
  middleIndex,
  voxelCoordinate,
} from '../../../src/dialogs/project/errorVolumeSlice';

/** Voxel (i, j, k) holds level 50 i + 10 j + k: every slice says where it was cut. */
const level = (i: number, j: number, k: number) => 50 * i + 10 * j + k;

function volume(over: Partial<ErrorVolume> = {}): ErrorVolume {
  const [nx, ny, nz] = over.resolution ?? [3, 4, 2];
  const bytes = new Uint8Array(nx * ny * nz);
  for (let i = 0; i < nx; i++)
    for (let j = 0; j < ny; j++)
      for (let k = 0; k < nz; k++) bytes[(i * ny + j) * nz + k] = level(i, j, k);
  return {
    resolution: [nx, ny, nz],
    fieldResolution: [nx, ny, nz],
    block: [1, 1, 1],
    boundsMin: [0, -2, 10],
    boundsMax: [3, 2, 12],
    max: 0.51,
    encoding: 'uint8-base64',
    levels: Buffer.from(bytes).toString('base64'),
    ...over,
  };
}

describe('errorVolumeSlice', () => {
  const v = decodeErrorVolume(volume());

  it('cuts a z slice with x to the right and y up, on the volume colour scale', () => {
    const s = errorVolumeSlice(v, 'z', 1);
    expect([s.axis, s.index, s.count, s.uAxis, s.vAxis]).toEqual(['z', 1, 2, 'x', 'y']);
    expect([s.image.width, s.image.height]).toEqual([3, 4]);
    expect(s.uRange).toEqual([0, 3]);
    expect(s.vRange).toEqual([-2, 2]);
    // levels[iv * width + iu] = voxel (iu, iv, 1)
    expect(s.image.levels[2 * 3 + 1]).toBe(level(1, 2, 1));
    expect([s.image.min, s.image.max, s.image.symmetric]).toEqual([0, 0.51, false]);
    // the slice's own largest error: voxel (2, 3, 1)
    expect(s.sliceMax).toBeCloseTo((level(2, 3, 1) / 255) * 0.51, 12);
    // cell-centred: the second of two cells of [10, 12]
    expect(s.coordinate).toBeCloseTo(11.5, 12);
  });

  it('cuts x slices as (y, z) and y slices as (x, z) images', () => {
    const sx = errorVolumeSlice(v, 'x', 2);
    expect([sx.uAxis, sx.vAxis, sx.image.width, sx.image.height]).toEqual(['y', 'z', 4, 2]);
    expect(sx.image.levels[1 * 4 + 3]).toBe(level(2, 3, 1));
    expect(sx.coordinate).toBeCloseTo(2.5, 12);
    const sy = errorVolumeSlice(v, 'y', 0);
    expect([sy.uAxis, sy.vAxis, sy.image.width, sy.image.height]).toEqual(['x', 'z', 3, 2]);
    expect(sy.image.levels[1 * 3 + 2]).toBe(level(2, 0, 1));
    expect(sy.coordinate).toBeCloseTo(-1.5, 12);
    expect(sy.vRange).toEqual([10, 12]);
  });

  it('clamps the index to the volume', () => {
    expect(errorVolumeSlice(v, 'x', 99).index).toBe(2);
    expect(errorVolumeSlice(v, 'x', -4).index).toBe(0);
    expect(errorVolumeSlice(v, 'y', Number.NaN).index).toBe(0);
  });

  it('starts at the block holding the middle sample, the old middle z slice', () => {
    expect(middleIndex(v, 'z')).toBe(1);
    expect(middleIndex(v, 'y')).toBe(2);
    const blocked = decodeErrorVolume(
      volume({ fieldResolution: [3, 4, 7], block: [1, 1, 4], boundsMin: [0, 0, 0] }),
    );
    expect(middleIndex(blocked, 'z')).toBe(0); // sample 3 is in block 0 (samples 0-3)
  });

  it('places a block at the centre of the samples it holds, the last one short', () => {
    const blocked = decodeErrorVolume(
      volume({
        fieldResolution: [3, 4, 7],
        block: [1, 1, 4],
        boundsMin: [0, 0, 0],
        boundsMax: [3, 4, 7],
      }),
    );
    expect(voxelCoordinate(blocked, 2, 0)).toBeCloseTo(2, 12); // samples 0-3, centres 0.5-3.5
    const last = errorVolumeSlice(blocked, 'z', 1);
    expect(last.samples).toEqual([4, 6]);
    expect(last.coordinate).toBeCloseTo(5.5, 12);
  });

  it('says when and how the volume was downsampled', () => {
    expect(blockNote(volume())).toBe('');
    expect(blockNote(volume({ fieldResolution: [6, 8, 3], block: [2, 2, 2] }))).toBe(
      "Shown at 3 × 4 × 2 of the field's 6 × 8 × 3 samples: each pixel is the largest error of a " +
        '2 × 2 × 2 block.',
    );
  });

  it('refuses levels of another size than the resolution', () => {
    expect(() => decodeErrorVolume({ ...volume(), resolution: [3, 4, 3] })).toThrow(
      'the error volume holds 24 bytes, not 3 × 4 × 3',
    );
  });
});
