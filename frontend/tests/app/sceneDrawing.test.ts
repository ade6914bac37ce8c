import { describe, expect, it } from 'vitest';
import { type DrawingTarget, SceneDrawing } from '../../src/app/sceneDrawing';
import { AddElementCommand } from '../../src/model/commands/addElement';
import { AddParticleCommand } from '../../src/model/commands/addParticle';
import { ReplaceSceneCommand } from '../../src/model/commands/replaceScene';
import { SetBoundsCommand } from '../../src/model/commands/setBounds';
import { EditorDocument, emptyScene, type Element, type Particle } from '../../src/model/document';
import { History } from '../../src/model/history';
import type { ViewContent } from '../../src/view/viewport';

/** Records what the drawing asks of the viewport. */
class Recorder implements DrawingTarget {
  readonly calls: string[] = [];
  content: ViewContent | null = null;
  gizmo: readonly number[] | null = null;
  frames = 0;
  setDimension(dim: 2 | 3): void {
    this.calls.push(`dimension ${dim}`);
  }
  setBounds(): void {
    this.calls.push('bounds');
  }
  setContent(content: ViewContent): void {
    this.content = content;
  }
  setGizmo(position: readonly number[] | null): void {
    this.gizmo = position;
  }
  setFrames(frames: readonly unknown[]): void {
    this.frames = frames.length;
  }
}

const CIRCLE = {
  id: 'ring',
  type: 'circle',
  order: 0,
  center: [0, 0, 0],
  radius: 1,
  sampling: { count: 6 },
  sigma: 0.3,
} as Element;

function setup(dim: 2 | 3 = 2) {
  const doc = new EditorDocument(emptyScene(dim));
  const history = new History();
  const view = new Recorder();
  const picked: { position: readonly number[]; elementKey: string }[][] = [];
  const tools = {
    draft: [[0, 1]],
    setGenerated: (items: (typeof picked)[0]) => picked.push(items),
  };
  const drawing = new SceneDrawing(doc, view, tools);
  return { doc, history, view, picked, drawing };
}

const particle = (position: number[], element?: string): Particle =>
  ({
    position,
    sigma: 0.5,
    order: 0,
    momentum: position.map((_, i) => (i === 0 ? 1 : 0)),
    ...(element && { element }),
  }) as Particle;

describe('SceneDrawing', () => {
  it(
    'fits the view at start and again for a new dimension; a new box only moves the ' + 'bounds',
    () => {
      const { doc, history, view } = setup();
      expect(view.calls).toEqual(['dimension 2']);
      history.execute(new SetBoundsCommand(doc, { min: [-4, -4], max: [4, 4] }));
      history.execute(new AddParticleCommand(doc, particle([0, 0])));
      history.execute(new ReplaceSceneCommand(doc, emptyScene(3), { label: 'New 3D scene' }));
      expect(view.calls).toEqual(['dimension 2', 'bounds', 'dimension 3']);
    },
  );

  it(
    'draws the particles, the selection and the draft, and the gizmo on one selected ' + 'particle',
    () => {
      const { doc, history, view } = setup(3);
      const add = new AddParticleCommand(doc, particle([1, 2, 3]));
      history.execute(add);
      expect(view.content?.particles).toHaveLength(1);
      expect(view.content?.draft).toEqual([[0, 1]]);
      expect(view.gizmo).toBeNull();
      doc.select({ particles: [add.key] });
      expect([...view.content!.selectedParticles]).toEqual([0]);
      expect(view.gizmo).toEqual([1, 2, 3]);
    },
  );

  it(
    'keeps the generated particles of elements only, picks them by element key, frames them on ' +
      'demand',
    () => {
      const { doc, history, view, picked, drawing } = setup(3);
      const add = new AddElementCommand(doc, CIRCLE);
      history.execute(add);
      const ring = Array.from({ length: 6 }, (_, k) => {
        const t = (2 * Math.PI * k) / 6;
        return particle([Math.cos(t), Math.sin(t), 0], 'ring');
      });
      drawing.setGenerated([particle([0, 0, 0]), ...ring]);
      drawing.redraw();
      expect(view.content?.generated).toHaveLength(6);
      expect(picked.at(-1)).toHaveLength(6);
      expect(picked.at(-1)![0].elementKey).toBe(doc.state.elementKeys[0]);
      expect(view.frames).toBe(0);
      drawing.setShowFrames(true);
      expect(view.frames).toBe(6);
      drawing.setShowFrames(false);
      expect(view.frames).toBe(0);
      expect(add.key).toBe(doc.state.elementKeys[0]);
    },
  );
});
