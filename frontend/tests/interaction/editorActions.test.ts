import { describe, expect, it } from 'vitest';
import {
  type ActionContext,
  duplicateOffset,
  runEditorAction,
} from '../../src/interaction/editorActions';
import { EditorController } from '../../src/interaction/editorController';
import { AddParticleCommand } from '../../src/model/commands/addParticle';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { History } from '../../src/model/history';

function setup(): ActionContext & { finished: number } {
  const doc = new EditorDocument(emptyScene(2));
  const history = new History();
  const view = {
    dim: 2 as const,
    worldToClient: (p: readonly number[]): [number, number] => [p[0], p[1]],
    clientToPlane: (x: number, y: number) => [x, y],
  };
  let visible = false;
  const ctx = {
    doc,
    history,
    controller: new EditorController(doc, history, view),
    help: {
      get visible() {
        return visible;
      },
      toggle: () => (visible = !visible),
      hide: () => (visible = false),
    },
    finished: 0,
    finishCurve: () => (ctx.finished += 1),
  };
  return ctx;
}

describe('runEditorAction', () => {
  it('duplicates the selection by an offset, selects the copies, deletes and undoes', () => {
    const ctx = setup();
    const add = new AddParticleCommand(ctx.doc, {
      position: [0, 0],
      sigma: 0.5,
      order: 0,
      momentum: [1, 0],
    });
    ctx.history.execute(add);
    ctx.doc.select({ particles: [add.key] });
    runEditorAction('duplicate', ctx);
    expect(ctx.doc.scene.particles.map((p) => p.position)).toEqual([
      [0, 0],
      duplicateOffset(ctx.doc.scene.bounds),
    ]);
    expect(ctx.doc.selection.particles).not.toContain(add.key);
    runEditorAction('delete', ctx);
    expect(ctx.doc.scene.particles).toHaveLength(1);
    runEditorAction('undo', ctx);
    expect(ctx.doc.scene.particles).toHaveLength(2);
    runEditorAction('redo', ctx);
    expect(ctx.doc.scene.particles).toHaveLength(1);
  });

  it('switches tools, finishes curves only with the curve tool, and Escape closes the help ' +
      'first', () => {
    const ctx = setup();
    runEditorAction('finish-curve', ctx);
    expect(ctx.finished).toBe(0);
    runEditorAction('tool-curve', ctx);
    expect(ctx.controller.tool).toBe('curve');
    runEditorAction('finish-curve', ctx);
    expect(ctx.finished).toBe(1);
    runEditorAction('help', ctx);
    expect(ctx.help.visible).toBe(true);
    runEditorAction('cancel', ctx);
    expect(ctx.help.visible).toBe(false);
    const [dx, dy, dz] = duplicateOffset({ min: [-3, -2, 0], max: [3, 2, 1] });
    expect(dx).toBeCloseTo(0.3, 12);
    expect(dy).toBeCloseTo(-0.2, 12);
    expect(dz).toBe(0);
  });
});
