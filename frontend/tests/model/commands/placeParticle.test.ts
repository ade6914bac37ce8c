import { describe, expect, it } from 'vitest';
import { PlaceParticleCommand } from '../../../src/model/commands/placeParticle';
import { History } from '../../../src/model/history';
import { createScene } from '../../../src/model/scene';
import { SceneModel } from '../../../src/model/sceneModel';

const TEMPLATE = { sigma: 0.4, momentum: [1, 0] as [number, number] };

function setup() {
  const model = new SceneModel(createScene({ bounds: { min: [-1, -1], max: [1, 1] } }));
  const revisions: number[] = [];
  model.events.on('changed', ({ revision }) => revisions.push(revision));
  return { model, history: new History(), revisions };
}

describe('PlaceParticleCommand', () => {
  it('adds the first particle, then moves it; undo and redo restore each step', () => {
    const { model, history, revisions } = setup();
    history.execute(new PlaceParticleCommand(model, [0.5, 0.25], TEMPLATE));
    expect(model.scene.particles).toEqual([{ position: [0.5, 0.25], sigma: 0.4, order: 0, momentum: [1, 0] }]);
    history.execute(new PlaceParticleCommand(model, [-0.5, 0], TEMPLATE));
    expect(model.scene.particles).toHaveLength(1);
    expect(model.scene.particles[0].position).toEqual([-0.5, 0]);

    history.undo();
    expect(model.scene.particles[0].position).toEqual([0.5, 0.25]);
    history.undo();
    expect(model.scene.particles).toEqual([]);
    history.redo();
    history.redo();
    expect(model.scene.particles[0].position).toEqual([-0.5, 0]);
    expect(revisions).toEqual([1, 2, 3, 4, 5, 6]);
  });

  it('keeps the moved particle\'s own sigma and momentum, not the template\'s', () => {
    const { model, history } = setup();
    history.execute(new PlaceParticleCommand(model, [0, 0], TEMPLATE));
    history.execute(new PlaceParticleCommand(model, [0.1, 0.1], { sigma: 2, momentum: [0, 3] }));
    expect(model.scene.particles[0]).toMatchObject({ sigma: 0.4, momentum: [1, 0] });
  });

  it('round-trips through JSON to a command with the same effect', () => {
    const { model } = setup();
    const original = new PlaceParticleCommand(model, [0.3, -0.2], TEMPLATE);
    const json = JSON.parse(JSON.stringify(original));
    expect(json.type).toBe(PlaceParticleCommand.TYPE);
    const copy = PlaceParticleCommand.fromJSON(model, json);
    copy.execute();
    const viaCopy = model.scene;
    copy.undo();
    original.execute();
    expect(model.scene).toEqual(viaCopy);
  });

  it('rejects a position of the wrong dimension and an undo before execute', () => {
    const { model } = setup();
    expect(() => new PlaceParticleCommand(model, [0, 0, 0], TEMPLATE)).toThrow(/position must have 2 coordinates, got 3/);
    expect(() => new PlaceParticleCommand(model, [0, 0], TEMPLATE).undo()).toThrow(/undo before execute/);
  });
});
