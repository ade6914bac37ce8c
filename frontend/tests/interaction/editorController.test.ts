import { describe, expect, it } from 'vitest';
import { EditorController } from '../../src/interaction/editorController';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { History } from '../../src/model/history';

/** A 2D view where one world unit is 100 px and the origin is at (500, 500), y up. */
const view = {
  dim: 2 as const,
  worldToClient: (p: readonly number[]): [number, number] => [500 + 100 * p[0], 500 - 100 * p[1]],
  clientToPlane: (x: number, y: number) => [(x - 500) / 100, (500 - y) / 100],
};
const at = (x: number, y: number, shiftKey = false) => ({
  clientX: 500 + 100 * x,
  clientY: 500 - 100 * y,
  button: 0,
  shiftKey,
  modKey: false,
});

function click(c: EditorController, x: number, y: number, shift = false) {
  const claimed = c.down(at(x, y, shift));
  c.up(at(x, y, shift), claimed);
}

function setup() {
  const doc = new EditorDocument(emptyScene(2));
  const history = new History();
  return { doc, history, c: new EditorController(doc, history, view) };
}

describe('EditorController', () => {
  it('adds particles where clicked (inside the box only), one undo step each', () => {
    const { doc, history, c } = setup();
    const hints: string[] = [];
    c.events.on('hint', ({ message }) => hints.push(message));
    click(c, 1, 0.5);
    click(c, 5, 0); // outside x -3..3
    expect(doc.scene.particles.map((p) => p.position)).toEqual([[1, 0.5]]);
    expect(hints[0]).toMatch(/inside the box/);
    expect(history.undoCount).toBe(1);
  });

  it('selects by click, shift-click and box, and drags the selection as one command', () => {
    const { doc, history, c } = setup();
    click(c, -1, 0);
    click(c, 1, 0);
    c.setTool('select');
    click(c, -1, 0);
    expect(doc.selection.particles).toHaveLength(1);
    click(c, 1, 0, true);
    expect(doc.selection.particles).toHaveLength(2);
    click(c, 2.5, 2.5); // empty: clears
    expect(doc.selection.particles).toHaveLength(0);
    c.down(at(-2, -1));
    c.move(at(0, 1), true);
    c.up(at(0, 1), true);
    expect(doc.selection.particles).toEqual([doc.state.particleKeys[0]]);

    const before = history.undoCount;
    c.down(at(-1, 0));
    for (const t of [0.25, 0.5, 1]) c.move(at(-1 + t, t), true);
    c.up(at(0, 1), true);
    expect(doc.scene.particles[0].position).toEqual([0, 1]);
    expect(history.undoCount).toBe(before + 1);
    history.undo();
    expect(doc.scene.particles[0].position).toEqual([-1, 0]);
  });

  it('the smoke tool asks for a puff where clicked in the box; the document stays', () => {
    const { doc, history, c } = setup();
    const puffs: number[][] = [];
    const hints: string[] = [];
    c.events.on('puff', ({ position }) => puffs.push(position));
    c.events.on('hint', ({ message }) => hints.push(message));
    c.setTool('smoke');
    click(c, 1.5, -0.5);
    click(c, 5, 0); // outside x -3..3
    expect(puffs).toEqual([[1.5, -0.5]]);
    expect(hints[0]).toMatch(/inside the box/);
    expect(doc.scene.particles).toHaveLength(0);
    expect(history.undoCount).toBe(0);
  });

  it('collects curve control points and drags them afterwards', () => {
    const { doc, c } = setup();
    c.setTool('curve');
    click(c, 0, 0);
    click(c, 1, 1);
    expect(c.draft).toEqual([
      [0, 0],
      [1, 1],
    ]);
    expect(c.takeDraft()).toEqual([
      [0, 0],
      [1, 1],
    ]);
    expect(c.draft).toEqual([]);
    c.setTool('select');
    doc.reset({
      ...doc.scene,
      elements: [
        {
          id: 'c',
          type: 'curve',
          sigma: 0.5,
          controlPoints: [
            [0, 0],
            [1, 1],
          ],
        },
      ],
    });
    c.down(at(1, 1));
    c.move(at(1.5, 1), true);
    c.up(at(1.5, 1), true);
    const curve = doc.scene.elements[0];
    expect(curve.type === 'curve' && curve.controlPoints[1]).toEqual([1.5, 1]);
  });

  it('Escape cancels a drag and pushes nothing', () => {
    const { doc, history, c } = setup();
    click(c, 0, 0);
    c.setTool('select');
    const before = history.undoCount;
    c.down(at(0, 0));
    c.move(at(1, 1), true);
    c.cancel();
    c.up(at(1, 1), true);
    expect(doc.scene.particles[0].position).toEqual([0, 0]);
    expect(history.undoCount).toBe(before);
  });

  it('3D: a press of the add tool is left to the camera (orbit); a click without drag places',
    () => {
      const doc = new EditorDocument(emptyScene(3));
      const history = new History();
      const view3 = {
        ...view,
        dim: 3 as const,
        clientToPlane: (x: number, y: number) => [(x - 500) / 100, (500 - y) / 100, 0],
      };
      const c = new EditorController(doc, history, view3);
      expect(c.tool).toBe('add');
      // a drag: not claimed (the orbit controls take it), nothing placed
      expect(c.down(at(0, 0))).toBe(false);
      c.move(at(0.5, 0.5), false);
      c.up(at(0.5, 0.5), false);
      expect(doc.scene.particles).toHaveLength(0);
      // a click: placed at the plane point under it
      expect(c.down(at(0.25, 0.5))).toBe(false);
      c.up(at(0.25, 0.5), false);
      expect(doc.scene.particles.map((p) => p.position)).toEqual([[0.25, 0.5, 0]]);
      expect(history.undoCount).toBe(1);
    });

  it('hovers the particle under the pointer and nothing once the pointer leaves the view', () => {
    const { c } = setup();
    click(c, 1, 0.5);
    c.setTool('select');
    const hovered: (number | null)[] = [];
    c.events.on('hover', ({ index }) => hovered.push(index));
    c.move(at(1.02, 0.5), false);
    c.move(at(-2, -1), false);
    c.move(at(1, 0.5), false);
    c.leave();
    c.leave(); // already nothing: no event
    expect(hovered).toEqual([0, null, 0, null]);
    // a drag keeps its own state: leaving mid-gesture changes nothing
    c.move(at(1, 0.5), false);
    c.down(at(1, 0.5));
    c.leave();
    expect(hovered).toEqual([0, null, 0, null, 0]);
    c.up(at(1, 0.5), true);
  });
});
