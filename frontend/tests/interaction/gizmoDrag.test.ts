import { describe, expect, it } from 'vitest';
import { GizmoDrag } from '../../src/interaction/gizmoDrag';
import { AddParticleCommand } from '../../src/model/commands/addParticle';
import { RemoveParticlesCommand } from '../../src/model/commands/removeParticles';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { History } from '../../src/model/history';

function setup() {
  const doc = new EditorDocument(emptyScene(3));
  const history = new History();
  const add = new AddParticleCommand(doc, {
    position: [0, 0, 0],
    sigma: 0.5,
    order: 0,
    momentum: [1, 0, 0],
  });
  history.execute(add);
  doc.select({ particles: [add.key] });
  return { doc, history, key: add.key, gizmo: new GizmoDrag(doc, history) };
}

describe('GizmoDrag', () => {
  it('moves the selected particle with the gizmo as one undo step', () => {
    const { doc, history, gizmo } = setup();
    const before = history.undoCount;
    gizmo.handle({ phase: 'start', position: [0, 0, 0] });
    gizmo.handle({ phase: 'move', position: [0.5, 0, 0] });
    gizmo.handle({ phase: 'move', position: [1, 0.5, -0.5] });
    expect(doc.scene.particles[0].position).toEqual([1, 0.5, -0.5]);
    expect(history.undoCount).toBe(before);
    gizmo.handle({ phase: 'end', position: [1, 0.5, -0.5] });
    expect(history.undoCount).toBe(before + 1);
    history.undo();
    expect(doc.scene.particles[0].position).toEqual([0, 0, 0]);
  });

  it('drags nothing without exactly one selected particle', () => {
    const { doc, history, gizmo } = setup();
    doc.clearSelection();
    const revision = doc.revision;
    gizmo.handle({ phase: 'start', position: [0, 0, 0] });
    gizmo.handle({ phase: 'move', position: [1, 0, 0] });
    gizmo.handle({ phase: 'end', position: [1, 0, 0] });
    expect(doc.revision).toBe(revision);
    expect(history.undoCount).toBe(1);
  });

  it('pushes nothing when the particle goes away mid-drag, and the next drag works', () => {
    const { doc, history, key, gizmo } = setup();
    gizmo.handle({ phase: 'start', position: [0, 0, 0] });
    gizmo.handle({ phase: 'move', position: [0.5, 0, 0] });
    history.execute(new RemoveParticlesCommand(doc, [key]));
    const undoCount = history.undoCount;
    gizmo.handle({ phase: 'move', position: [0.7, 0, 0] });
    gizmo.handle({ phase: 'end', position: [0.7, 0, 0] });
    expect(history.undoCount).toBe(undoCount);
    history.undo();
    doc.select({ particles: [doc.state.particleKeys[0]] });
    gizmo.handle({ phase: 'start', position: [0.5, 0, 0] });
    gizmo.handle({ phase: 'move', position: [0, 1, 0] });
    gizmo.handle({ phase: 'end', position: [0, 1, 0] });
    expect(doc.scene.particles[0].position).toEqual([0, 1, 0]);
  });
});
