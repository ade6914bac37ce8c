import { describe, expect, it } from 'vitest';
import { TracerTrails } from '../../src/model/tracerTrails';

describe('TracerTrails', () => {
  it('keeps the last positions of each dot, newest first, and starts again on a respawn', () => {
    const trails = new TracerTrails(2, 2, 3);
    const out = new Float32Array(3);
    const step = (a: number, b: number, restarted = -1) =>
      trails.record([a, 0, b, 1], (k) => k === restarted);
    step(0, 10);
    step(1, 11);
    step(2, 12);
    step(3, 13);
    expect(Array.from(trails.filled)).toEqual([3, 3]);
    trails.positionAt(0, 0, out, 0);
    expect(Array.from(out)).toEqual([3, 0, 0]);
    trails.positionAt(1, 2, out, 0);
    expect(Array.from(out)).toEqual([11, 1, 0]);
    step(4, 50, 1);
    expect(Array.from(trails.filled)).toEqual([3, 1]);
    step(5, 51);
    expect(trails.filled[1]).toBe(2);
  });

  it('refuses a trail shorter than two positions', () => {
    expect(() => new TracerTrails(2, 1, 1)).toThrow(/length must be an integer >= 2, got 1/);
  });
});
