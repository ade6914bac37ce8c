import { describe, expect, it } from 'vitest';
import {
  SCHEMA_VERSION,
  containsPoint,
  createScene,
  withParticles,
  zeroJet,
} from '../../src/model/scene';

describe('createScene', () => {
  it('builds an empty schema-v1 document with a divergence-free kernel by default', () => {
    const scene = createScene({ bounds: { min: [-1, -1], max: [1, 1] } });
    expect(scene).toEqual({
      schemaVersion: SCHEMA_VERSION,
      dim: 2,
      kernel: { a: 1 },
      bounds: { min: [-1, -1], max: [1, 1] },
      particles: [],
      elements: [],
    });
    expect(JSON.parse(JSON.stringify(scene))).toEqual(scene);
  });

  it('does not share the bounds arrays it was given', () => {
    const bounds = { min: [-1, -1] as [number, number], max: [1, 1] as [number, number] };
    const scene = createScene({ bounds });
    bounds.min[0] = -5;
    expect(scene.bounds.min[0]).toBe(-1);
  });

  it.each([
    [{ min: [1, -1], max: [1, 1] }, /bounds\.min\[0\] must be < bounds\.max\[0\]/],
    [{ min: [-1, 2], max: [1, 1] }, /bounds\.min\[1\]/],
    [{ min: [-1, -1, -1], max: [1, 1, 1] }, /bounds must have 2 coordinates/],
  ])('rejects bad bounds %j', (bounds, message) => {
    expect(() => createScene({ bounds: bounds as never })).toThrow(message);
  });

  it('rejects a kernel blend outside [0, 1]', () => {
    expect(() => createScene({ kernelA: 1.5 })).toThrow(/kernel a must be in \[0, 1\], got 1.5/);
  });
});

describe('zeroJet', () => {
  it('copies its vectors and validates sigma', () => {
    const position: [number, number] = [0.5, 0.25];
    const p = zeroJet(position, 0.3, [1, 0]);
    position[0] = 9;
    expect(p).toEqual({ position: [0.5, 0.25], sigma: 0.3, order: 0, momentum: [1, 0] });
    expect(() => zeroJet([0, 0], 0, [1, 0])).toThrow(/sigma must be > 0, got 0/);
    expect(() => zeroJet([0, 0], Number.NaN, [1, 0])).toThrow(/sigma/);
    expect(() => zeroJet([0, 0], 1, [1, 0, 0])).toThrow(/same length/);
  });
});

describe('containsPoint / withParticles', () => {
  const scene = createScene({ bounds: { min: [-2, -1], max: [2, 1] } });

  it('includes the boundary and excludes points outside or of the wrong dimension', () => {
    expect(containsPoint(scene.bounds, [2, -1])).toBe(true);
    expect(containsPoint(scene.bounds, [0, 1.0001])).toBe(false);
    expect(containsPoint(scene.bounds, [-2.5, 0])).toBe(false);
    expect(containsPoint(scene.bounds, [0, 0, 0])).toBe(false);
  });

  it('returns a new document and leaves the old one untouched', () => {
    const p = zeroJet([0, 0], 0.5, [1, 0]);
    const next = withParticles(scene, [p]);
    expect(next).not.toBe(scene);
    expect(scene.particles).toHaveLength(0);
    expect(next.particles).toEqual([p]);
    expect(next.particles[0].position).not.toBe(p.position);
  });
});
