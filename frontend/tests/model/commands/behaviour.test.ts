import { describe, expect, it } from 'vitest';
import { AddElementCommand } from '../../../src/model/commands/addElement';
import { AddParticleCommand } from '../../../src/model/commands/addParticle';
import { DuplicateCommand } from '../../../src/model/commands/duplicate';
import { MoveControlPointCommand } from '../../../src/model/commands/moveControlPoint';
import { RemoveElementsCommand } from '../../../src/model/commands/removeElements';
import { RemoveParticlesCommand } from '../../../src/model/commands/removeParticles';
import { ReplaceSceneCommand } from '../../../src/model/commands/replaceScene';
import { SetBoundsCommand } from '../../../src/model/commands/setBounds';
import { SetElementPropertyCommand } from '../../../src/model/commands/setElementProperty';
import { SetKernelACommand } from '../../../src/model/commands/setKernelA';
import { SetParticlePropertyCommand } from '../../../src/model/commands/setParticleProperty';
import { History } from '../../../src/model/history';
import { fixtureDoc, fixtureScene } from '../fixtures';

describe('particle commands', () => {
  it('remove puts particles back at their indices with their keys, and prunes the ' +
      'selection', () => {
    const doc = fixtureDoc();
    const history = new History();
    doc.select({ particles: ['p1', 'p2'] });
    history.execute(new RemoveParticlesCommand(doc, ['p3', 'p1']));
    expect(doc.state.particleKeys).toEqual(['p2', 'p4']);
    expect(doc.selection.particles).toEqual(['p2']);
    history.undo();
    expect(doc.state.particleKeys).toEqual(['p1', 'p2', 'p3', 'p4']);
    expect(doc.scene.particles).toEqual(fixtureScene().particles);
  });

  it('gives a new particle a key never used before, even after undo', () => {
    const doc = fixtureDoc();
    const history = new History();
    const particle = {
      position: [0, 1] as [number, number],
      sigma: 0.2,
      order: 0 as const,
      momentum: [1, 1] as [number, number],
    };
    const first = new AddParticleCommand(doc, particle);
    history.execute(first);
    history.undo();
    const second = new AddParticleCommand(doc, particle);
    expect(second.key).not.toBe(first.key);
    expect([...doc.state.particleKeys, ...doc.state.elementKeys]).not.toContain(second.key);
  });

  it('refuses an invalid particle when it is added', () => {
    const doc = fixtureDoc();
    expect(
      () => new AddParticleCommand(doc, { position: [0, 0], sigma: 1, order: 1, momentum: [0, 0] }),
    ).toThrow(/invalid particle: mu is required at \/particles\/4\/mu/);
    expect(
      () =>
        new AddParticleCommand(doc, { position: [0, 0], sigma: 1, order: 0, momentum: [0, 0, 0] }),
    ).toThrow(/invalid particle: .* at \/particles\/4\/momentum/);
    expect(
      () =>
        new AddParticleCommand(
          doc,
          { position: [0, 0], sigma: 1, order: 0, momentum: [0, 0] },
          { index: 9 },
        ),
    ).toThrow(/index must be in 0\.\.4, got 9/);
  });

  it('switching mode drops the other kind of fields and adds zeros of the right shape', () => {
    const doc = fixtureDoc();
    new SetParticlePropertyCommand(doc, ['p2'], { field: 'mode', value: 'constrained' }).execute();
    expect(doc.particle('p2')).toEqual({
      position: [1, 1],
      sigma: 0.4,
      order: 1,
      id: 'spinner',
      targetVelocity: [0, 0],
      targetGradient: [
        [0, 0],
        [0, 0],
      ],
    });
    new SetParticlePropertyCommand(doc, ['p2'], { field: 'order', value: 0 }).execute();
    expect(doc.particle('p2')).toEqual({
      position: [1, 1],
      sigma: 0.4,
      order: 0,
      id: 'spinner',
      targetVelocity: [0, 0],
    });
    new SetParticlePropertyCommand(doc, ['p2'], { field: 'mode', value: 'free' }).execute();
    expect(doc.particle('p2')).toEqual({
      position: [1, 1],
      sigma: 0.4,
      order: 0,
      id: 'spinner',
      momentum: [0, 0],
    });
  });

  it.each([
    [
      ['p1'],
      { field: 'targetVelocity', value: [1, 0] },
      /targetVelocity is only allowed on a constrained particle/,
    ],
    [
      ['p1'],
      {
        field: 'mu',
        value: [
          [0, 1],
          [0, 0],
        ],
      },
      /mu is only allowed on a free particle|mu is only allowed on a 1-jet/,
    ],
    [['p3'], { field: 'momentum', value: [1, 0] }, /momentum is only allowed on a free particle/],
    [
      ['p2'],
      {
        field: 'mu',
        value: [
          [0, 1, 0],
          [0, 0, 0],
          [0, 0, 0],
        ],
      },
      /mu must be a 2x2 matrix/,
    ],
    [['p1'], { field: 'sigma', value: 0 }, /sigma must be > 0, got 0/],
    [['p1'], { field: 'position', value: [0, Number.NaN] }, /position must be 2 finite numbers/],
    [['nope'], { field: 'sigma', value: 1 }, /no particle with key "nope"/],
  ] as const)('refuses %j %j at construction', (keys, change, message) => {
    const doc = fixtureDoc();
    expect(() => new SetParticlePropertyCommand(doc, keys, change as never)).toThrow(message);
  });

  it('duplicate gives copied elements fresh ids and copied particles no id or element', () => {
    const doc = fixtureDoc();
    const command = new DuplicateCommand(
      doc,
      { particles: ['p4'], elements: ['e5', 'e6'] },
      [1, 0],
    );
    command.execute();
    const ids = doc.scene.elements.map((e) => e.id);
    expect(ids).toEqual(['loop', 'ring', 'lattice', 'loop-2', 'ring-2']);
    expect(doc.scene.elements[3]).toMatchObject({
      type: 'curve',
      controlPoints: [
        [0, -1],
        [2, -1],
        [2, 1],
      ],
    });
    expect(doc.scene.elements[4]).toMatchObject({ type: 'circle', center: [1, 0] });
    expect(doc.scene.particles[4]).toEqual({
      position: [3, -2],
      sigma: 0.4,
      order: 0,
      momentum: [0.1, 0.2],
    });
  });
});

describe('element commands', () => {
  it('refuse an element that would not be schema-valid, naming the path', () => {
    const doc = fixtureDoc();
    expect(() => new SetElementPropertyCommand(doc, 'e6', ['radius'], -1)).toThrow(
      /invalid element: .* at \/elements\/1\/radius/,
    );
    expect(() => new SetElementPropertyCommand(doc, 'e6', ['type'], 'helix')).toThrow(
      /type cannot be changed/,
    );
    expect(
      () =>
        new AddElementCommand(doc, {
          id: 'ring',
          type: 'circle',
          center: [0, 0],
          radius: 1,
          sigma: 1,
        }),
    ).toThrow(/id "ring" is already in use/);
    expect(
      () =>
        new AddElementCommand(doc, { id: 'c', type: 'circle', center: [0, 0], sigma: 1 } as never),
    ).toThrow(/radius is required at \/elements\/3\/radius/);
    expect(() => new SetElementPropertyCommand(doc, 'e5', ['id'], 'ring')).toThrow(
      /already in use/,
    );
  });

  it("renaming an element id renames its particles' references; removing it removes them", () => {
    const doc = fixtureDoc();
    const history = new History();
    history.execute(new SetElementPropertyCommand(doc, 'e5', ['id'], 'stroke'));
    expect(doc.particle('p4').element).toBe('stroke');
    history.execute(new RemoveElementsCommand(doc, ['e5']));
    expect(doc.state.particleKeys).toEqual(['p1', 'p2', 'p3']);
    history.undo();
    history.undo();
    expect(doc.scene).toEqual(fixtureScene());
  });

  it('setting order 0 also removes the gradient; a whole new sigma profile replaces the ' +
      'number', () => {
    const doc = fixtureDoc();
    new SetElementPropertyCommand(doc, 'e5', ['order'], 0).execute();
    expect(doc.element('e5')).not.toHaveProperty('gradient');
    new SetElementPropertyCommand(doc, 'e5', ['sigma'], { values: [0.3, 0.6, 0.3] }).execute();
    expect(doc.element('e5')).toMatchObject({ sigma: { values: [0.3, 0.6, 0.3] } });
    expect(SetElementPropertyCommand.read(doc, 'e5', ['sigma', 'values', 1])).toBe(0.6);
  });

  it('moveControlPoint refuses non-curves and out-of-range indices', () => {
    const doc = fixtureDoc();
    expect(() => new MoveControlPointCommand(doc, 'e6', 0, [0, 0], [1, 1])).toThrow(
      /is a circle, not a curve/,
    );
    expect(() => new MoveControlPointCommand(doc, 'e5', 3, [0, 0], [1, 1])).toThrow(
      /index must be in 0\.\.2, got 3/,
    );
  });
});

describe('scene commands', () => {
  it('refuse a bad kernel a, bad bounds and an invalid replacement scene', () => {
    const doc = fixtureDoc();
    expect(() => new SetKernelACommand(doc, 1.5)).toThrow(/kernel a must be in \[0, 1\], got 1.5/);
    expect(() => new SetBoundsCommand(doc, { min: [0, 0], max: [1, 0] })).toThrow(
      /bounds.min\[1\] must be < bounds.max\[1\], got 0 and 0/,
    );
    expect(() => new SetBoundsCommand(doc, { min: [0, 0, 0], max: [1, 1, 1] })).toThrow(
      /bounds.min must be 2 finite numbers/,
    );
    expect(() => new ReplaceSceneCommand(doc, { ...fixtureScene(), dim: 4 })).toThrow(
      /scene is not valid: .* at \/dim/,
    );
  });

  it('replaceScene gives the new scene fresh keys and clears a selection that no longer ' +
      'exists', () => {
    const doc = fixtureDoc();
    doc.select({ particles: ['p1'], elements: ['e5'] });
    const scene = fixtureScene();
    new ReplaceSceneCommand(doc, scene).execute();
    expect(doc.selection).toEqual({ particles: [], elements: [] });
    expect(doc.state.particleKeys.some((k) => ['p1', 'p2', 'p3', 'p4'].includes(k))).toBe(false);
    expect(doc.scene).toEqual(scene);
    expect(doc.scene).not.toBe(scene);
  });
});
