import { describe, expect, it } from 'vitest';
import { AddParticleCommand } from '../../src/model/commands/addParticle';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { History } from '../../src/model/history';
import { EditorController, type ViewGeometry } from '../../src/interaction/editorController';
import { SnapSettings, snappedOffset, snapPoint, snapValue } from '../../src/interaction/snapping';

describe('snapping maths', () => {
  it('rounds to the nearest multiple of the step, without float noise', () => {
    expect(snapValue(0.37, 0.25)).toBe(0.25);
    expect(snapValue(0.38, 0.25)).toBe(0.5);
    expect(snapValue(-0.37, 0.25)).toBe(-0.25);
    expect(snapValue(0.31, 0.1)).toBe(0.3);
    expect(Object.is(snapValue(-0.01, 0.5), -0)).toBe(false);
  });

  it('snaps the first `axes` coordinates and keeps the rest', () => {
    expect(snapPoint([0.3, 0.8, 0.33], 0.5)).toEqual([0.5, 1, 0.5]);
    expect(snapPoint([0.3, 0.8, 0.33], 0.5, 2)).toEqual([0.5, 1, 0.33]);
  });

  it('snappedOffset puts the anchor on the grid and the offset moves the rest rigidly', () => {
    const anchor = [0.1, -0.2];
    const offset = snappedOffset(anchor, [0.62, 0.5], 0.25);
    expect(offset[0] + anchor[0]).toBeCloseTo(0.75, 12);
    expect(offset[1] + anchor[1]).toBeCloseTo(0.25, 12);
    expect(snappedOffset([0, 0, 0.3], [0.1, 0.6, 0], 0.5, 2)).toEqual([0, 0.5, 0]);
  });

  it('refuses a step that is not > 0', () => {
    expect(() => snapValue(1, 0)).toThrow(/snap step must be a number > 0, got 0/);
    expect(() => new SnapSettings().setStep(-1)).toThrow(/snap step must be a number > 0, got -1/);
  });

  it('SnapSettings reports changes once, and only real changes', () => {
    const snap = new SnapSettings();
    const seen: unknown[] = [];
    snap.events.on('changed', (e) => seen.push(e));
    expect(snap.active).toBeNull();
    snap.toggle();
    snap.setEnabled(true);
    snap.setStep(0.5);
    snap.setStep(0.5);
    expect(seen).toEqual([
      { enabled: true, step: 0.25 },
      { enabled: true, step: 0.5 },
    ]);
    expect(snap.active).toBe(0.5);
  });
});

/** The identity view: client pixels = world units x 100, y up. */
const view: ViewGeometry = {
  dim: 2,
  worldToClient: (p) => [p[0] * 100, -p[1] * 100],
  clientToPlane: (x, y) => [x / 100, -y / 100],
};
const at = (x: number, y: number, shiftKey = false) => ({
  clientX: x * 100,
  clientY: -y * 100,
  button: 0,
  shiftKey,
  modKey: false,
});

describe('the editor snaps placing and dragging when snapping is on', () => {
  it('a click of the add tool places the particle on the grid', () => {
    const doc = new EditorDocument(emptyScene(2));
    const snap = new SnapSettings({ enabled: true, step: 0.5 });
    const controller = new EditorController(doc, new History(), view, { snap });
    controller.setTool('add');
    controller.down(at(0.61, -0.3));
    controller.up(at(0.61, -0.3), true);
    expect(doc.scene.particles[0].position).toEqual([0.5, -0.5]);
    snap.setEnabled(false);
    controller.down(at(0.61, -0.3));
    controller.up(at(0.61, -0.3), true);
    expect(doc.scene.particles[1].position).toEqual([0.61, -0.3]);
  });

  it('a drag lands the grabbed particle on the grid and moves the selection as one piece, one ' +
      'undo step', () => {
    const doc = new EditorDocument(emptyScene(2));
    const history = new History();
    const a = new AddParticleCommand(doc, {
      position: [0.1, 0.1],
      sigma: 0.5,
      order: 0,
      momentum: [1, 0],
    });
    const b = new AddParticleCommand(doc, {
      position: [1.1, 0.3],
      sigma: 0.5,
      order: 0,
      momentum: [1, 0],
    });
    history.execute(a);
    history.execute(b);
    doc.select({ particles: [a.key, b.key] });
    const controller = new EditorController(doc, history, view, {
      snap: new SnapSettings({ enabled: true, step: 0.25 }),
    });
    controller.setTool('select');
    const undo = history.undoCount;
    controller.down(at(0.1, 0.1));
    controller.move(at(0.5, 0.4), true);
    controller.move(at(0.93, 0.68), true);
    controller.up(at(0.93, 0.68), true);
    const [pa, pb] = doc.scene.particles.map((p) => p.position);
    expect(pa).toEqual([1, 0.75]);
    expect(pb[0] - pa[0]).toBeCloseTo(1, 12);
    expect(pb[1] - pa[1]).toBeCloseTo(0.2, 12);
    expect(history.undoCount).toBe(undo + 1);
  });
});
