import { inflateRawSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { type NpyArray, NpzError, parseNpy, readNpz } from '../../src/model/npzArchive';
import { FrameError, frameFromNpz } from '../../src/model/simulationFrame';

const inflateRaw = async (bytes: Uint8Array) => new Uint8Array(inflateRawSync(bytes));
const bytesOf = (lines: string[]) => new Uint8Array(Buffer.from(lines.join(''), 'base64'));

/**
 * Written by jetsolve's own writer (write_npz_frame, np.savez: stored members): a 2D frame over
 * [0, 4] x [-1, 2] with density[i, j] = (3 i + j) / 10 on 4 x 3 cells, temperature = 2 density,
 * velocity (1, 0) except (1, -2) at cell (2, 1).
 */
const JETSOLVE_FRAME = bytesOf([
  'UEsDBC0AAAAAAAAAIQDO1tBn//////////8OABQAYm91bmRzX21pbi5ucHkBABAAkAAAAAAAAACQAAAAAAAAAJNOVU',
  '1QWQEAdgB7J2Rlc2NyJzogJzxmOCcsICdmb3J0cmFuX29yZGVyJzogRmFsc2UsICdzaGFwZSc6ICgyLCksIH0gICAg',
  'ICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAKAAAAAAAAAAAAAA',
  'AAAADwv1BLAwQtAAAAAAAAACEAEVpSp///////////DgAUAGJvdW5kc19tYXgubnB5AQAQAJAAAAAAAAAAkAAAAAAA',
  'AACTTlVNUFkBAHYAeydkZXNjcic6ICc8ZjgnLCAnZm9ydHJhbl9vcmRlcic6IEZhbHNlLCAnc2hhcGUnOiAoMiwpLC',
  'B9ICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgCgAAAAAA',
  'ABBAAAAAAAAAAEBQSwMELQAAAAAAAAAhAMfR0Vv//////////wwAFABzYW1wbGluZy5ucHkBABAAkAAAAAAAAACQAA',
  'AAAAAAAJNOVU1QWQEAdgB7J2Rlc2NyJzogJzxVNCcsICdmb3J0cmFuX29yZGVyJzogRmFsc2UsICdzaGFwZSc6ICgp',
  'LCB9ICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAKYw',
  'AAAGUAAABsAAAAbAAAAFBLAwQtAAAAAAAAACEApLGfqv//////////EgAUAGZvcm1hdF92ZXJzaW9uLm5weQEAEACI',
  'AAAAAAAAAIgAAAAAAAAAk05VTVBZAQB2AHsnZGVzY3InOiAnPGk4JywgJ2ZvcnRyYW5fb3JkZXInOiBGYWxzZSwgJ3',
  'NoYXBlJzogKCksIH0gICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAg',
  'ICAgICAgIAoBAAAAAAAAAFBLAwQtAAAAAAAAACEAbCmCTf//////////CwAUAGRlbnNpdHkubnB5AQAQALAAAAAAAA',
  'AAsAAAAAAAAACTTlVNUFkBAHYAeydkZXNjcic6ICc8ZjQnLCAnZm9ydHJhbl9vcmRlcic6IEZhbHNlLCAnc2hhcGUn',
  'OiAoNCwgMyksIH0gICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgIC',
  'AgCgAAAADNzMw9zcxMPpqZmT7NzMw+AAAAP5qZGT8zMzM/zcxMP2ZmZj8AAIA/zcyMP1BLAwQtAAAAAAAAACEAhy0x',
  'QP//////////DwAUAHRlbXBlcmF0dXJlLm5weQEAEACwAAAAAAAAALAAAAAAAAAAk05VTVBZAQB2AHsnZGVzY3InOi',
  'AnPGY0JywgJ2ZvcnRyYW5fb3JkZXInOiBGYWxzZSwgJ3NoYXBlJzogKDQsIDMpLCB9ICAgICAgICAgICAgICAgICAg',
  'ICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgIAoAAAAAzcxMPs3MzD6amRk/zcxMPwAAgD+amZ',
  'k/MzOzP83MzD9mZuY/AAAAQM3MDEBQSwMELQAAAAAAAAAhAJaeXbn//////////wwAFAB2ZWxvY2l0eS5ucHkBABAA',
  '4AAAAAAAAADgAAAAAAAAAJNOVU1QWQEAdgB7J2Rlc2NyJzogJzxmNCcsICdmb3J0cmFuX29yZGVyJzogRmFsc2UsIC',
  'dzaGFwZSc6ICg0LCAzLCAyKSwgfSAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAgICAg',
  'ICAgICAgICAKAACAPwAAAAAAAIA/AAAAAAAAgD8AAAAAAACAPwAAAAAAAIA/AAAAAAAAgD8AAAAAAACAPwAAAAAAAI',
  'A/AAAAwAAAgD8AAAAAAACAPwAAAAAAAIA/AAAAAAAAgD8AAAAAUEsBAi0DLQAAAAAAAAAhAM7W0GeQAAAAkAAAAA4A',
  'AAAAAAAAAAAAAIABAAAAAGJvdW5kc19taW4ubnB5UEsBAi0DLQAAAAAAAAAhABFaUqeQAAAAkAAAAA4AAAAAAAAAAA',
  'AAAIAB0AAAAGJvdW5kc19tYXgubnB5UEsBAi0DLQAAAAAAAAAhAMfR0VuQAAAAkAAAAAwAAAAAAAAAAAAAAIABoAEA',
  'AHNhbXBsaW5nLm5weVBLAQItAy0AAAAAAAAAIQCksZ+qiAAAAIgAAAASAAAAAAAAAAAAAACAAW4CAABmb3JtYXRfdm',
  'Vyc2lvbi5ucHlQSwECLQMtAAAAAAAAACEAbCmCTbAAAACwAAAACwAAAAAAAAAAAAAAgAE6AwAAZGVuc2l0eS5ucHlQ',
  'SwECLQMtAAAAAAAAACEAhy0xQLAAAACwAAAADwAAAAAAAAAAAAAAgAEnBAAAdGVtcGVyYXR1cmUubnB5UEsBAi0DLQ',
  'AAAAAAAAAhAJaeXbngAAAA4AAAAAwAAAAAAAAAAAAAAIABGAUAAHZlbG9jaXR5Lm5weVBLBQYAAAAABwAHAKIBAAA2',
  'BgAAAAA=',
]);

/**
 * np.savez_compressed (deflated members) of the same box and density, big-endian float64 in
 * Fortran order, without a velocity.
 */
const COMPRESSED_FORTRAN = bytesOf([
  'UEsDBC0AAAAIAAAAIQDO1tBn//////////8OABQAYm91bmRzX21pbi5ucHkBABAAkAAAAAAAAABJAAAAAAAAAJvsF+',
  'obEMnIUMZQrZ6SWpxcpG6loG6TZqGuo6Cell9UUpSYF59flJIKEndLzClOBYoXZyQWpAL5GkY6mjoKtQoUAC4GFPBh',
  'PwBQSwMELQAAAAgAAAAhABFaUqf//////////w4AFABib3VuZHNfbWF4Lm5weQEAEACQAAAAAAAAAEwAAAAAAAAAm+',
  'wX6hsQychQxlCtnpJanFykbqWgbpNmoa6joJ6WX1RSlJgXn1+UkgoSd0vMKU4FihdnJBakAvkaRjqaOgq1ChQALgYw',
  'EHCA0AwOAFBLAwQtAAAACAAAACEAWs3CXv//////////CwAUAGRlbnNpdHkubnB5AQAQAOAAAAAAAAAAdQAAAAAAAA',
  'Cb7BfqGxDJyFDGUK2eklqcXKRupaBul2ahrqOgnpZfVFKUmBefX5SSChIPKSpNBQoXZyQWpAK5GiY6CsaaOgq1CuQD',
  'LgYosL9sbOwAoh9D6TdnzhwA0TtnzlwAom9C6WdpaQkg+gNU30mo+AMo/yWU/xFCAwBQSwECLQMtAAAACAAAACEAzt',
  'bQZ0kAAACQAAAADgAAAAAAAAAAAAAAgAEAAAAAYm91bmRzX21pbi5ucHlQSwECLQMtAAAACAAAACEAEVpSp0wAAACQ',
  'AAAADgAAAAAAAAAAAAAAgAGJAAAAYm91bmRzX21heC5ucHlQSwECLQMtAAAACAAAACEAWs3CXnUAAADgAAAACwAAAA',
  'AAAAAAAAAAgAEVAQAAZGVuc2l0eS5ucHlQSwUGAAAAAAMAAwCxAAAAxwEAAAAA',
]);

describe('readNpz and frameFromNpz', () => {
  it('reads a frame written by jetsolve: keys, shapes, ij order to x fastest', async () => {
    const arrays = await readNpz(JETSOLVE_FRAME, inflateRaw);
    expect([...arrays.keys()].sort()).toEqual(
      ['bounds_max', 'bounds_min', 'density', 'format_version', 'temperature', 'velocity'],
    );
    expect(arrays.get('velocity')!.shape).toEqual([4, 3, 2]);
    const frame = frameFromNpz(arrays);
    expect(frame).toMatchObject({
      dim: 2,
      resolution: [4, 3],
      hasVelocity: true,
      scalars: ['density', 'temperature'],
      shown: 'density',
    });
    expect(frame.grid.shape).toEqual([4, 3, 1]);
    expect(frame.grid.min).toEqual([0, -1]);
    expect(frame.grid.max).toEqual([4, 2]);
    // cell (i, j) at data[j * nx + i]
    for (let i = 0; i < 4; i++)
      for (let j = 0; j < 3; j++)
        expect(frame.grid.data[j * 4 + i]).toBeCloseTo((3 * i + j) / 10, 6);
  });

  it('inflates deflated members and reorders Fortran, big-endian float64 arrays', async () => {
    const frame = frameFromNpz(await readNpz(COMPRESSED_FORTRAN, inflateRaw));
    expect(frame.hasVelocity).toBe(false);
    for (let i = 0; i < 4; i++)
      for (let j = 0; j < 3; j++)
        expect(frame.grid.data[j * 4 + i]).toBeCloseTo((3 * i + j) / 10, 6);
  });

  it('shows the speed when the frame has no scalar', () => {
    const arrays = new Map([
      ['bounds_min', { shape: [2], data: Float64Array.of(0, 0) }],
      ['bounds_max', { shape: [2], data: Float64Array.of(1, 1) }],
      ['velocity', { shape: [1, 2, 2], data: Float64Array.of(3, 4, 0, 1) }],
    ]);
    const frame = frameFromNpz(arrays);
    expect(frame.shown).toBe('speed');
    expect(Array.from(frame.grid.data)).toEqual([5, 1]);
  });

  it('refuses what is not a frame, naming the array', async () => {
    type Entry = [string, NpyArray];
    const box: Entry[] = [
      ['bounds_min', { shape: [2], data: Float64Array.of(0, 0) }],
      ['bounds_max', { shape: [2], data: Float64Array.of(1, 1) }],
    ];
    const frame = (...more: Entry[]) => frameFromNpz(new Map([...box, ...more]));
    expect(() => frame()).toThrow(FrameError);
    expect(() => frame()).toThrow(/neither a velocity nor a density/);
    expect(() => frame(['density', { shape: [2, 1], data: Float64Array.of(1, NaN) }])).toThrow(
      /density holds NaN/,
    );
    expect(() =>
      frame(
        ['density', { shape: [2, 1], data: Float64Array.of(1, 2) }],
        ['velocity', { shape: [1, 2, 2], data: new Float64Array(4) }],
      ),
    ).toThrow(/grid is/);
    expect(() => frameFromNpz(new Map())).toThrow(/bounds_min/);
    await expect(readNpz(new Uint8Array(100), inflateRaw)).rejects.toThrow(NpzError);
    expect(() => parseNpy(new Uint8Array(20))).toThrow(/not a .npy file/);
  });
});
