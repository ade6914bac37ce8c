import { describe, expect, it } from 'vitest';
import { RemoveElementsCommand } from '../../src/model/commands/removeElements';
import { RemoveParticlesCommand } from '../../src/model/commands/removeParticles';
import { SetElementPropertyCommand } from '../../src/model/commands/setElementProperty';
import { SetKernelACommand } from '../../src/model/commands/setKernelA';
import { SetParticlePropertyCommand } from '../../src/model/commands/setParticleProperty';
import { ControlPointDrag, ParticleDrag } from '../../src/model/drag';
import { type Command, History } from '../../src/model/history';
import { fixtureDoc, fixtureScene } from './fixtures';

function clock() {
  const t = { now: 0 };
  return { t, now: () => t.now };
}

describe('a drag is one undo step', () => {
  it('previews every pointer move, then pushes one command from the pointer-down positions', () => {
    const doc = fixtureDoc();
    const history = new History();
    const reasons: string[] = [];
    doc.events.on('changed', ({ reason }) => reasons.push(reason));
    const drag = ParticleDrag.begin(doc, ['p1', 'p2']);
    for (let k = 1; k <= 5; k += 1) drag.moveBy([0.1 * k, -0.2 * k]);
    expect(history.undoCount).toBe(0);
    expect(doc.particle('p1').position).toEqual([0.5, -1]);
    const command = drag.end(history);
    expect(command?.from).toEqual([
      [0, 0],
      [1, 1],
    ]);
    expect(command?.to).toEqual([
      [0.5, -1],
      [1.5, 0],
    ]);
    expect(history.undoCount).toBe(1);
    expect(reasons).toEqual([
      'preview',
      'preview',
      'preview',
      'preview',
      'preview',
      'moveParticles',
    ]);
    history.undo();
    expect(doc.scene).toEqual(fixtureScene());
    history.redo();
    expect(doc.particle('p2').position).toEqual([1.5, 0]);
  });

  it('pushes nothing for a click without movement, and cancel restores the start', () => {
    const doc = fixtureDoc();
    const history = new History();
    expect(ParticleDrag.begin(doc, ['p1']).end(history)).toBeNull();
    const reasons: string[] = [];
    doc.events.on('changed', ({ reason }) => reasons.push(reason));
    const drag = ParticleDrag.begin(doc, ['p1']);
    drag.moveTo([[2, 2]]);
    drag.cancel();
    expect(doc.scene).toEqual(fixtureScene());
    // the restore is the gesture's last change, not one more step of it (main.ts tells the session)
    expect(reasons).toEqual(['preview', 'cancel']);
    // dragged back to where it started: no command, and the gesture ends with an ordinary change
    const back = ParticleDrag.begin(doc, ['p1']);
    back.moveTo([[2, 2]]);
    back.moveTo([[0, 0]]);
    expect(back.end(history)).toBeNull();
    expect(reasons.slice(2)).toEqual(['preview', 'preview', 'gestureEnd']);
    expect(history.undoCount).toBe(0);
    expect(() => drag.moveTo([[1, 1]])).toThrow(/drag already ended/);
  });

  it('a particle deleted while dragged (the keyboard is live during a drag): the drag moves and ' +
      'pushes nothing more', () => {
    const doc = fixtureDoc();
    const history = new History();
    const drag = ParticleDrag.begin(doc, ['p1']);
    drag.moveBy([0.5, 0.5]);
    history.execute(new RemoveParticlesCommand(doc, ['p1']));
    const count = doc.scene.particles.length;
    expect(() => drag.moveBy([1, 1])).not.toThrow();
    expect(drag.end(history)).toBeNull();
    expect(doc.state.particleKeys).not.toContain('p1');
    expect(doc.scene.particles).toHaveLength(count);
    expect(history.undoCount).toBe(1); // the deletion alone, undoable
    history.undo();
    expect(doc.state.particleKeys).toContain('p1');
    // Escape after the deletion puts nothing back either
    const again = ParticleDrag.begin(doc, ['p1']);
    history.execute(new RemoveParticlesCommand(doc, ['p1']));
    expect(() => again.cancel()).not.toThrow();
    expect(doc.state.particleKeys).not.toContain('p1');
  });

  it('a curve deleted while one of its points is dragged: the drag moves and pushes nothing ' +
      'more', () => {
    const doc = fixtureDoc();
    const history = new History();
    const drag = ControlPointDrag.begin(doc, 'e5', 1);
    drag.moveTo([3, 3]);
    history.execute(new RemoveElementsCommand(doc, ['e5']));
    expect(() => drag.moveTo([4, 4])).not.toThrow();
    expect(drag.end(history)).toBeNull();
    expect(doc.state.elementKeys).not.toContain('e5');
    expect(history.undoCount).toBe(1);
  });

  it('drags a control point as one step', () => {
    const doc = fixtureDoc();
    const history = new History();
    const drag = ControlPointDrag.begin(doc, 'e5', 1);
    drag.moveTo([1.2, -1.1]);
    drag.moveTo([1.4, -1.3]);
    drag.end(history);
    expect(history.undoCount).toBe(1);
    expect(doc.element('e5')).toMatchObject({
      controlPoints: [
        [-1, -1],
        [1.4, -1.3],
        [1, 1],
      ],
    });
    history.undo();
    expect(doc.scene).toEqual(fixtureScene());
  });
});

describe('merging consecutive edits of the same field', () => {
  it('turns a slider drag into one undo step that undoes to the value before the drag', () => {
    const doc = fixtureDoc();
    const { t, now } = clock();
    const history = new History({ now, mergeWindowMs: 500 });
    for (const a of [0.9, 0.7, 0.5, 0.3]) {
      history.execute(new SetKernelACommand(doc, a));
      t.now += 100;
    }
    expect(history.undoCount).toBe(1);
    expect(doc.scene.kernel.a).toBe(0.3);
    history.undo();
    expect(doc.scene.kernel.a).toBe(1);
    history.redo();
    expect(doc.scene.kernel.a).toBe(0.3);
  });

  it('does not merge different fields, different particles, after seal(), after undo, or past ' +
      'the ' +
      'window', () => {
    const doc = fixtureDoc();
    const { t, now } = clock();
    const history = new History({ now, mergeWindowMs: 500 });
    const sigma = (keys: string[], value: number) =>
      new SetParticlePropertyCommand(doc, keys, { field: 'sigma', value });
    history.execute(sigma(['p1'], 0.6));
    history.execute(sigma(['p1'], 0.7)); // merged
    history.execute(sigma(['p2'], 0.7)); // other particle
    history.execute(
      new SetParticlePropertyCommand(doc, ['p2'], { field: 'momentum', value: [1, 1] }),
    ); // other field
    history.seal();
    history.execute(
      new SetParticlePropertyCommand(doc, ['p2'], { field: 'momentum', value: [2, 2] }),
    );
    t.now += 501;
    history.execute(
      new SetParticlePropertyCommand(doc, ['p2'], { field: 'momentum', value: [3, 3] }),
    );
    expect(history.undoCount).toBe(5);
    history.undo();
    history.execute(
      new SetParticlePropertyCommand(doc, ['p2'], { field: 'momentum', value: [4, 4] }),
    );
    expect(history.undoCount).toBe(5);
    const actions: string[] = [];
    history.events.on('changed', ({ action }) => actions.push(action));
    history.execute(new SetElementPropertyCommand(doc, 'e6', ['radius'], 1.1));
    history.execute(new SetElementPropertyCommand(doc, 'e6', ['radius'], 1.2));
    expect(actions).toEqual(['execute', 'merge']);
    // undo all: back to the fixture
    while (history.undo());
    expect(doc.scene).toEqual(fixtureScene());
  });
});

describe('history limit', () => {
  it('keeps the newest `limit` steps and drops the oldest', () => {
    const state = { value: 0 };
    const add = (n: number): Command => ({
      type: 'add',
      execute: () => void (state.value += n),
      undo: () => void (state.value -= n),
      toJSON: () => ({ type: 'add', n }),
    });
    const history = new History({ limit: 3 });
    for (const n of [1, 2, 4, 8, 16]) history.execute(add(n));
    expect(history.undoCount).toBe(3);
    expect(history.toJSON().done).toEqual([
      { type: 'add', n: 4 },
      { type: 'add', n: 8 },
      { type: 'add', n: 16 },
    ]);
    while (history.undo());
    expect(state.value).toBe(3); // the dropped 1 + 2 stay applied
    expect(() => new History({ limit: 0 })).toThrow(/limit must be an integer >= 1, got 0/);
  });

  it('clear() forgets every step and says so', () => {
    const history = new History();
    const doc = fixtureDoc();
    history.execute(new SetKernelACommand(doc, 0.5));
    const seen: Array<[string, boolean]> = [];
    history.events.on('changed', ({ action, canUndo }) => seen.push([action, canUndo]));
    history.clear();
    expect(seen).toEqual([['clear', false]]);
    expect(history.undo()).toBe(false);
  });
});
