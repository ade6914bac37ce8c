import { describe, expect, it } from 'vitest';
import { SetKernelACommand } from '../../src/model/commands/setKernelA';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { checkScene } from '../../src/model/sceneSemantics';
import { getIn, jsonEqual, setIn } from '../../src/model/keyPath';
import { fixtureDoc, fixtureScene } from './fixtures';

describe('EditorDocument', () => {
  it('keys particles and elements in order and finds them by key', () => {
    const doc = fixtureDoc();
    expect(doc.state.particleKeys).toEqual(['p1', 'p2', 'p3', 'p4']);
    expect(doc.state.elementKeys).toEqual(['e5', 'e6', 'e7']);
    expect(doc.particle('p2').id).toBe('spinner');
    expect(doc.element('e6').id).toBe('ring');
    expect(() => doc.particle('e5')).toThrow(/no particle with key "e5"/);
  });

  it('emits changed with an increasing revision and the reason', () => {
    const doc = fixtureDoc();
    const seen: Array<[number, string]> = [];
    doc.events.on('changed', ({ revision, reason, scene }) =>
      seen.push([revision, `${reason}:${scene.kernel.a}`]),
    );
    new SetKernelACommand(doc, 0.5).execute();
    doc.reset(fixtureScene());
    expect(seen).toEqual([
      [1, 'setKernelA:0.5'],
      [2, 'reset:1'],
    ]);
  });

  it('marks the changes made in asGestureStep (nested or failing too), and drag previews, as ' +
      'gesture steps', () => {
    const doc = fixtureDoc();
    const steps: boolean[] = [];
    doc.events.on('changed', ({ gestureStep }) => steps.push(gestureStep));
    doc.asGestureStep(() => new SetKernelACommand(doc, 0.5).execute());
    doc.asGestureStep(() => doc.asGestureStep(() => new SetKernelACommand(doc, 0.6).execute()));
    expect(() =>
      doc.asGestureStep(() => {
        throw new Error('refused');
      }),
    ).toThrow('refused');
    new SetKernelACommand(doc, 0.7).execute(); // the slider's last step
    doc.apply(doc.state, 'preview');
    expect(steps).toEqual([true, true, false, true]);
  });

  it('endGesture announces the state once more, as an ordinary change, only after a gesture ' +
      'step', () => {
    const doc = fixtureDoc();
    const seen: string[] = [];
    doc.events.on('changed', ({ reason, gestureStep, revision }) =>
      seen.push(`${revision}:${reason}:${gestureStep}`),
    );
    doc.endGesture(); // nothing in progress: nothing
    doc.asGestureStep(() => new SetKernelACommand(doc, 0.5).execute());
    const before = doc.scene;
    doc.endGesture(); // the gesture ended on its last step's value
    expect(doc.scene).toBe(before);
    doc.endGesture(); // already ended
    new SetKernelACommand(doc, 0.4).execute();
    doc.endGesture(); // after an ordinary change: nothing
    expect(seen).toEqual(['1:setKernelA:true', '2:gestureEnd:false', '3:setKernelA:false']);
  });

  it('selects, toggles (shift-click) and refuses unknown keys; selection is not in the ' +
      'scene', () => {
    const doc = fixtureDoc();
    const seen: unknown[] = [];
    doc.events.on('selectionChanged', (s) => seen.push(s));
    doc.select({ particles: ['p1', 'p1', 'p2'] });
    doc.toggleSelection({ particles: ['p2', 'p3'], elements: ['e5'] });
    expect(doc.selection).toEqual({ particles: ['p1', 'p3'], elements: ['e5'] });
    expect(() => doc.select({ particles: ['zz'] })).toThrow(/no particle with key "zz"/);
    expect(seen).toHaveLength(2);
    expect(doc.scene).toEqual(fixtureScene());
  });

  it('refuses a state whose keys do not match the scene', () => {
    const doc = new EditorDocument(fixtureScene());
    expect(() => doc.apply({ ...doc.state, particleKeys: ['p1'] }, 'x')).toThrow(
      /particleKeys must have 4 entries, got 1/,
    );
    expect(() => doc.apply({ ...doc.state, elementKeys: ['p1', 'e6', 'e7'] }, 'x')).toThrow(
      /keys must be unique/,
    );
  });
});

describe('key-path helpers', () => {
  it('setIn copies only the path and leaves the original untouched', () => {
    const scene = fixtureScene();
    const frozen = JSON.stringify(scene);
    const next = setIn(scene, ['elements', 0, 'controlPoints', 1, 0], 9);
    expect(JSON.stringify(scene)).toBe(frozen);
    expect(getIn(next, ['elements', 0, 'controlPoints', 1])).toEqual([9, -1]);
    expect(next.particles).toBe(scene.particles);
    expect(next.elements[1]).toBe(scene.elements[1]);
    expect(jsonEqual(setIn(next, ['elements', 0, 'controlPoints', 1, 0], 1), scene)).toBe(true);
  });

  it('deletes object keys with undefined, creates missing objects, and refuses bad indices', () => {
    expect(setIn({ a: 1, b: 2 }, ['a'], undefined)).toEqual({ b: 2 });
    expect(setIn({}, ['g', 'mode'], 'absolute')).toEqual({ g: { mode: 'absolute' } });
    expect(() => setIn([1, 2], [5], 0)).toThrow(/index 5 is out of range 0\.\.2/);
    expect(() => setIn([1, 2], [0], undefined)).toThrow(/cannot delete an array item/);
    expect(() => setIn({ a: 1 }, ['a', 'b'], 0)).toThrow(/cannot step into 1/);
  });
});

describe('emptyScene', () => {
  it.each([2, 3] as const)('is a valid, empty %dD scene with a divergence-free kernel', (dim) => {
    const scene = emptyScene(dim);
    expect(checkScene(scene).errors).toEqual([]);
    expect([
      scene.dim,
      scene.bounds.min.length,
      scene.particles.length,
      scene.elements.length,
      scene.kernel.a,
    ]).toEqual([dim, dim, 0, 0, 1]);
  });

  it('refuses bounds of the wrong dimension or with min >= max', () => {
    expect(() => emptyScene(3, { min: [0, 0], max: [1, 1] })).toThrow(/bounds must be 3D/);
    expect(() => emptyScene(2, { min: [0, 1], max: [1, 1] })).toThrow(/min < max/);
  });
});
