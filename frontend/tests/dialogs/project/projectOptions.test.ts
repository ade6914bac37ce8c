import { describe, expect, it } from 'vitest';
import { formatOfFile, projectionReport } from '../../../src/api/projectClient';
import {
  DEFAULT_FORM,
  describeDefaults,
  type ProjectionForm,
  projectionQuery,
  voxelSize,
} from '../../../src/dialogs/project/projectOptions';

const form = (over: Partial<ProjectionForm>): ProjectionForm => ({ ...DEFAULT_FORM, ...over });
const query = (over: Partial<ProjectionForm>, voxel = 0.1) => {
  const result = projectionQuery(form(over), voxel);
  if (!result.ok) throw new Error(result.message);
  return Object.fromEntries(result.query);
};

describe('projectionQuery', () => {
  it('the defaults ask for a grid layout, automatic sigma, order 0 and the default ridge', () => {
    expect(query({})).toEqual({ layout: 'grid', order: '0', ridge: '1e-8' });
  });

  it('passes particles, a manual sigma, order 1 and the layout', () => {
    expect(
      query({
        layout: 'adaptive',
        particles: ' 300 ',
        sigmaMode: 'manual',
        sigma: '0.25',
        order: 1,
        ridge: '0',
      }),
    ).toEqual({ layout: 'adaptive', order: '1', particles: '300', sigma: '0.25', ridge: '0' });
  });

  it(
    'converts a spacing in voxels to world units with the grid cell size; world units pass as ' +
      'they are',
    () => {
      expect(Number(query({ spacing: '4', spacingUnit: 'voxels' }, 0.125).spacing)).toBeCloseTo(
        0.5,
        12,
      );
      expect(query({ spacing: '0.3', spacingUnit: 'world' }, 0.125).spacing).toBe('0.3');
    },
  );

  it('a sigma typed while the mode is auto is not sent', () => {
    expect(query({ sigmaMode: 'auto', sigma: '0.5' })).not.toHaveProperty('sigma');
  });

  it.each([
    [
      { particles: '0' },
      'particles',
      'Particles must be a whole number from 1 to 200,000, got "0"',
    ],
    [{ particles: '2.5' }, 'particles', 'Particles must be a whole number'],
    [{ particles: '200001' }, 'particles', 'Particles must be'],
    [{ spacing: '-1' }, 'spacing', 'Spacing must be a number > 0, got "-1"'],
    [{ spacing: 'abc' }, 'spacing', 'Spacing must be'],
    [
      { sigmaMode: 'manual' as const, sigma: '' },
      'sigma',
      'Sigma must be a number > 0 (or choose auto), got ""',
    ],
    [{ sigmaMode: 'manual' as const, sigma: '0' }, 'sigma', 'Sigma must be'],
    [{ ridge: '-1e-3' }, 'ridge', 'Ridge must be a number >= 0'],
  ])('%j is refused naming %s', (over, field, message) => {
    const result = projectionQuery(form(over), 0.1);
    expect(result.ok).toBe(false);
    if (!result.ok) {
      expect(result.field).toBe(field);
      expect(result.message).toContain(message);
    }
  });
});

describe('helpers', () => {
  it('voxelSize is the mean cell size', () => {
    expect(voxelSize([0.1, 0.2, 0.3])).toBeCloseTo(0.2, 12);
  });

  it('describeDefaults says what the server will do with blank fields', () => {
    expect(describeDefaults(form({}), [32, 32])).toBe(
      'grid layout, about 64 particles (1 per 4² voxels), automatic sigma (sweep), order 0',
    );
    expect(
      describeDefaults(
        form({ particles: '49', sigmaMode: 'manual', sigma: '0.4', order: 1 }),
        [8, 8, 8],
      ),
    ).toBe('grid layout, 49 particles, sigma 0.4, order 1');
    expect(describeDefaults(form({ spacing: '3' }), [8, 8, 8])).toContain('spacing 3 voxels');
  });

  it.each([
    ['cache.NPZ', 'npz'],
    ['a.vti', 'vti'],
    ['smoke.vdb', 'vdb'],
    ['ue.fga', 'fga'],
    ['unity.vf', 'vf'],
    ['scene.jetfield.json', null],
    ['vf', null],
  ])('formatOfFile(%s) = %s', (name, format) => expect(formatOfFile(name)).toBe(format));

  it('a job report without the error slice is refused naming the field', () => {
    expect(() =>
      projectionReport({
        relativeL2: 0.1,
        rms: 0.1,
        max: 0.1,
        particles: 1,
        sigma: 1,
        divergence: {},
        bytes: {},
        baseline: {},
        sweep: [],
      }),
    ).toThrow('report.errorSlice is not object');
  });

  it('an image whose levels do not fill width × height is refused', () => {
    const baseline = { relativeL2: 0.1, rms: 0.1, max: 0.1, resolution: [2, 2], floats: 8 };
    const errorSlice = {
      image: { width: 2, height: 2, min: 0, max: 1, symmetric: false, levels: [1, 2, 3] },
    };
    expect(() =>
      projectionReport({
        relativeL2: 0.1,
        rms: 0.1,
        max: 0.1,
        particles: 1,
        sigma: 1,
        divergence: {},
        bytes: {},
        baseline,
        sweep: [],
        errorSlice,
      }),
    ).toThrow('report.errorSlice.image.levels has 3 values, not 2 × 2');
  });
});

describe('a ratio of the .jetz file', () => {
  const ratioQuery = (over: Partial<ProjectionForm>) => {
    const result = projectionQuery(form(over), 1);
    if (!result.ok) throw new Error(result.message);
    return Object.fromEntries(result.query);
  };

  it('asks for the ratio and precision only: the server fits count, spacing and order', () => {
    const q = ratioQuery({ ratioMode: '10', spacing: '3', particles: '99', order: 1 });
    expect(q).toEqual({ layout: 'grid', ratio: '10', precision: 'float32', ridge: '1e-8' });
    expect(ratioQuery({ ratioMode: 'custom', ratio: '12.5', precision: 'float16' })).toEqual({
      layout: 'grid',
      ratio: '12.5',
      precision: 'float16',
      ridge: '1e-8',
    });
  });

  it('sends the order with a given sigma: the server has no held-out error to choose by', () => {
    const manual = { ratioMode: '10', sigmaMode: 'manual', sigma: '0.3', order: 1 } as const;
    expect(ratioQuery(manual)).toMatchObject({ ratio: '10', sigma: '0.3', order: '1' });
    expect(describeDefaults(form(manual), [64, 64])).toMatch(/sigma 0\.3, order 1$/);
  });

  it('refuses a custom ratio that is not above 1, and layouts that store positions', () => {
    const bad = projectionQuery(form({ ratioMode: 'custom', ratio: '1' }), 1);
    expect(bad).toEqual({
      ok: false,
      field: 'ratio',
      message: 'The ratio must be a number > 1 (R in R : 1), got "1"',
    });
    const blankRatio = projectionQuery(form({ ratioMode: 'custom', ratio: ' ' }), 1);
    expect(blankRatio.ok).toBe(false);
    const poisson = projectionQuery(form({ ratioMode: '30', layout: 'poisson' }), 1);
    expect(poisson.ok === false && poisson.field).toBe('layout');
  });

  it('describes the bytes it will write', () => {
    expect(describeDefaults(form({ ratioMode: '10' }), [64, 64])).toBe(
      'grid layout, a .jetz file of about 3,277 bytes (10 : 1 of the 32,768 bytes of raw ' +
        'float32 samples, float32), automatic sigma (sweep), the order with the least held-out ' +
        'error',
    );
  });
});
