import { describe, expect, it } from 'vitest';
import { indicesInRect, nearestWithin, rectFromCorners } from '../../src/interaction/picking';

describe('picking', () => {
  const points = [
    { x: 0, y: 0 },
    { x: 10, y: 0 },
    { x: 10, y: 3 },
  ];

  it('finds the nearest point within the radius, or -1', () => {
    expect(nearestWithin(points, { x: 1, y: 1 }, 5)).toBe(0);
    expect(nearestWithin(points, { x: 10, y: 2 }, 5)).toBe(2);
    expect(nearestWithin(points, { x: 30, y: 30 }, 5)).toBe(-1);
    expect(() => nearestWithin(points, { x: 0, y: 0 }, -1)).toThrow(/radius/);
  });

  it('selects the points inside a box dragged in any direction', () => {
    const rect = rectFromCorners({ x: 12, y: 4 }, { x: 5, y: -1 });
    expect(rect).toEqual({ left: 5, right: 12, top: -1, bottom: 4 });
    expect(indicesInRect(points, rect)).toEqual([1, 2]);
  });
});
