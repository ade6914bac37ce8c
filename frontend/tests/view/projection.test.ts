import { describe, expect, it } from 'vitest';
import { clientToWorld, fitFrustum, worldToClient } from '../../src/view/projection';

describe('fitFrustum', () => {
  it.each([0.5, 1, 1.5, 3])(
    'keeps aspect %f, centres the box and contains it with the margin',
    (aspect) => {
      const min = [-3, -1];
      const max = [1, 2];
      const f = fitFrustum(min, max, aspect, 0.1);
      expect((f.right - f.left) / (f.top - f.bottom)).toBeCloseTo(aspect, 12);
      expect((f.left + f.right) / 2).toBeCloseTo(-1, 12);
      expect((f.bottom + f.top) / 2).toBeCloseTo(0.5, 12);
      expect(f.left).toBeLessThanOrEqual(-3 - 0.2 + 1e-12);
      expect(f.right).toBeGreaterThanOrEqual(1 + 0.2 - 1e-12);
      expect(f.bottom).toBeLessThanOrEqual(-1 - 0.15 + 1e-12);
      expect(f.top).toBeGreaterThanOrEqual(2 + 0.15 - 1e-12);
      // tight along one axis
      const tightX = Math.abs(f.right - f.left - 4 * 1.1) < 1e-12;
      const tightY = Math.abs(f.top - f.bottom - 3 * 1.1) < 1e-12;
      expect(tightX || tightY).toBe(true);
    },
  );

  it('rejects a non-positive aspect', () => {
    expect(() => fitFrustum([0, 0], [1, 1], 0)).toThrow(/aspect must be > 0, got 0/);
  });
});

describe('clientToWorld / worldToClient', () => {
  const rect = { left: 10, top: 20, width: 400, height: 200 };
  const frustum = fitFrustum([-2, -1], [2, 1], 2, 0);

  it('maps the corners of the element to the corners of the frustum, y up', () => {
    expect(clientToWorld(10, 20, rect, frustum)).toEqual([-2, 1]);
    expect(clientToWorld(410, 220, rect, frustum)).toEqual([2, -1]);
    expect(clientToWorld(210, 120, rect, frustum)).toEqual([0, 0]);
  });

  it('are inverse to each other', () => {
    for (const [x, y] of [
      [0.3, -0.7],
      [-1.9, 0.99],
      [1.234, 0.5],
    ]) {
      const [cx, cy] = worldToClient(x, y, rect, frustum);
      const [wx, wy] = clientToWorld(cx, cy, rect, frustum);
      expect(wx).toBeCloseTo(x, 12);
      expect(wy).toBeCloseTo(y, 12);
    }
  });
});
