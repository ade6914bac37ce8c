import { describe, expect, it } from 'vitest';
import { clamped, clampOffset, clampPoint } from '../../src/interaction/boxClamp';
import { EditorController } from '../../src/interaction/editorController';
import { GizmoDrag } from '../../src/interaction/gizmoDrag';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { History } from '../../src/model/history';

const box = { min: [-3, -2], max: [3, 2] };

describe('box clamp', () => {
  it('stops a point and a group at the faces, keeping the group together', () => {
    expect(clampPoint([4, -5], box)).toEqual([3, -2]);
    expect(clampPoint([1, 1], box)).toEqual([1, 1]);
    const from = [
      [0, 0],
      [2, 1],
    ];
    expect(clampOffset(from, [5, 5], box)).toEqual([1, 1]);
    expect(clampOffset(from, [-1, -0.5], box)).toEqual([-1, -0.5]);
    // a point already outside is not pushed further, nor pulled back
    expect(clampOffset([[4, 0]], [1, 0], box)).toEqual([0, 0]);
    expect(clampOffset([[4, 0]], [-2, 0], box)).toEqual([-2, 0]);
    expect(clamped([1, 1], [1, 1])).toBe(false);
    expect(clamped([5, 1], [3, 1])).toBe(true);
  });

  it('a particle dragged past the box stops at its face, and the user is told once', () => {
    const doc = new EditorDocument(emptyScene(2, { min: [-3, -2], max: [3, 2] }));
    const history = new History();
    const view = {
      dim: 2 as const,
      worldToClient: (p: readonly number[]): [number, number] => [
        500 + 100 * p[0],
        500 - 100 * p[1],
      ],
      clientToPlane: (x: number, y: number) => [(x - 500) / 100, (500 - y) / 100],
    };
    const at = (x: number, y: number) => ({
      clientX: 500 + 100 * x,
      clientY: 500 - 100 * y,
      button: 0,
      shiftKey: false,
      modKey: false,
    });
    const c = new EditorController(doc, history, view);
    const hints: string[] = [];
    c.events.on('hint', ({ message }) => hints.push(message));
    c.up(at(1, 0), c.down(at(1, 0)));
    c.setTool('select');
    c.down(at(1, 0));
    for (const x of [2, 4, 6, 8]) c.move(at(x, 0), true);
    c.up(at(8, 0), true);
    expect(doc.scene.particles[0].position).toEqual([3, 0]);
    expect(hints.filter((h) => h.startsWith('Kept inside the box'))).toHaveLength(1);
    expect(history.undoCount).toBe(2);
  });

  it('the 3D gizmo keeps its particle in the box', () => {
    const doc = new EditorDocument(emptyScene(3));
    doc.reset({
      ...doc.scene,
      particles: [{ position: [0, 0, 0], sigma: 0.5, order: 0, momentum: [1, 0, 0] }],
    });
    doc.select({ particles: [doc.state.particleKeys[0]] });
    const hints: string[] = [];
    const gizmo = new GizmoDrag(doc, new History(), (m) => hints.push(m));
    gizmo.handle({ phase: 'start', position: [0, 0, 0] });
    gizmo.handle({ phase: 'move', position: [0, 9, -9] });
    gizmo.handle({ phase: 'move', position: [0, 10, -9] });
    gizmo.handle({ phase: 'end', position: [0, 10, -9] });
    expect(doc.scene.particles[0].position).toEqual([0, 3, -3]);
    expect(hints).toHaveLength(1);
  });
});
