import { describe, expect, it } from 'vitest';
import {
  type TimelineDoc,
  statesAt,
  statesOfParticles,
  timelineOf,
  withKey,
  withoutKey,
  wrapTime,
} from '../../src/model/keyframes';
import { checkScene } from '../../src/model/sceneSemantics';
import { fixtureScene, readExample } from './fixtures';

const example = () => readExample('timeline_2d.json');
const timeline = () => timelineOf(example()) as TimelineDoc;

describe('keyframes', () => {
  it.each(['bezier', 'linear'] as const)('%s interpolation passes through every key', (mode) => {
    const t = { ...timeline(), interpolation: mode };
    for (const key of t.keys) {
      const states = statesAt(t, key.time);
      for (const raw of key.particles) {
        const got = states.find((s) => s.id === raw.id)!;
        expect(got.position).toEqual(raw.position);
        expect(got.momentum).toEqual(raw.momentum);
        expect(got.sigma).toBe(raw.sigma);
        expect(got.mu).toEqual(raw.mu ?? [[0, 0], [0, 0]]);
      }
    }
  });

  it('is the weighted mean between keys when linear, as the Python timeline', () => {
    const t = { ...timeline(), interpolation: 'linear' as const, loop: false };
    const gust = statesAt(t, 0.5).find((s) => s.id === 'gust')!;
    expect(gust.position[0]).toBeCloseTo(-0.5, 12);
    expect(gust.position[1]).toBeCloseTo(0.25, 12);
    expect(statesAt(t, 9).find((s) => s.id === 'gust')!.position).toEqual([1, 0]);
  });

  it('matches the Bezier of backend/jetsolve/timeline between keys', () => {
    // the Python Timeline at t = 0.5 of the example (Catmull-Rom tangents, one-sided at the start)
    const gust = statesAt(timeline(), 0.5).find((s) => s.id === 'gust')!;
    expect(gust.position[0]).toBeCloseTo(-0.5, 12);
    expect(gust.position[1]).toBeCloseTo(0.3125, 12);
  });

  it('wraps time when the timeline loops and holds it otherwise', () => {
    expect(wrapTime(timeline(), 2.5)).toBeCloseTo(0.5, 12);
    expect(wrapTime(timeline(), 2)).toBe(2);
    expect(wrapTime({ ...timeline(), loop: false }, 2.5)).toBe(2.5);
  });

  it('adds, replaces and removes keys, and the scene stays valid', () => {
    const states = statesOfParticles(fixtureScene().particles);
    let scene = withKey(fixtureScene(), 1, states);
    scene = withKey(scene, 0, states);
    scene = withKey(scene, 1, states.map((s) => ({ ...s, sigma: 0.7 })));
    const t = timelineOf(scene)!;
    expect(t.keys.map((k) => k.time)).toEqual([0, 1]);
    expect(t.keys[1].particles[0].sigma).toBe(0.7);
    expect(checkScene(scene).errors).toEqual([]);
    scene = withoutKey(withoutKey(scene, 0), 1);
    expect(timelineOf(scene)).toBeNull();
    expect('timeline' in scene).toBe(false);
  });
});
