import { describe, expect, it } from 'vitest';
import type { Element } from '../../src/model/generated/scene';
import { ElementLayer } from '../../src/view/elementLayer';

const curve = (y: number): Element =>
  ({
    id: `c${y}`,
    type: 'curve',
    controlPoints: [
      [0, y, 0],
      [1, y, 0],
      [2, y + 1, 0],
    ],
    spline: 'polyline',
    closed: false,
    sampling: { count: 3 },
  }) as unknown as Element;

describe('ElementLayer', () => {
  it('draws a path and handles per curve, and draws nothing anew for the same elements, ' +
      'selection ' +
      'and draft', () => {
    const layer = new ElementLayer();
    const elements = [curve(0), curve(2)];
    layer.set(elements, new Set([1]), []);
    expect(layer.object.children.length).toBe(4);
    const before = layer.object.children.map(
      (c) => (c as unknown as { geometry: unknown }).geometry,
    );
    // a particle drag's redraw: the same list (the scene keeps it), an equal selection, no draft
    layer.set(elements, new Set([1]), []);
    const after = layer.object.children.map(
      (c) => (c as unknown as { geometry: unknown }).geometry,
    );
    after.forEach((g, i) => expect(g).toBe(before[i]));
    // a new selection, a new list or a draft: drawn again
    layer.set(elements, new Set([0]), []);
    expect((layer.object.children[0] as unknown as { geometry: unknown }).geometry).not.toBe(
      before[0],
    );
    const moved = [curve(0), curve(3)];
    layer.set(moved, new Set([0]), []);
    const handles = layer.object.children[3] as unknown as {
      geometry: { getAttribute(n: string): { getY(i: number): number } };
    };
    expect(handles.geometry.getAttribute('position').getY(0)).toBe(3);
    layer.set(moved, new Set([0]), [
      [0, 0, 0],
      [1, 1, 0],
    ]);
    expect(layer.object.children.length).toBe(6);
    // the draft finished or dropped: gone again, the elements unchanged
    layer.set(moved, new Set([0]), []);
    expect(layer.object.children.length).toBe(4);
    layer.dispose();
  });
});
