import { describe, expect, it } from 'vitest';
import type { DynamicsRun } from '../../src/api/dynamicsClient';
import { DynamicsPlayer, type MotionScreen } from '../../src/app/dynamicsPlayer';
import { timelineOf, type TimelineDoc } from '../../src/model/keyframes';
import { readExample } from '../model/fixtures';

const SCENERY = { dim: 2 as const, a: 1, bounds: { min: [-2, -2], max: [2, 2] } };

/** Three frames, 0.5 apart, of one particle moving right. */
function run(): DynamicsRun {
  const mu = [[[[0, 0], [0, 0]]], [[[0, 0], [0, 0]]], [[[0, 0], [0, 0]]]];
  return {
    t: [0, 0.5, 1],
    q: [[[-1, 0]], [[-0.5, 0]], [[0, 0]]],
    p: [[[1, 0]], [[1, 0]], [[1, 0]]],
    mu,
    energy: [0.5, 0.5, 0.5],
    sigma: 0.5,
    a: 1,
    blend: 0,
    energySummary: { start: 0.5, end: 0.5, relativeDrift: 0 },
    warnings: [],
  };
}

function screen() {
  type Tick = (() => void) | null;
  type Shown = { particles: (readonly number[])[] | null; lines: number; tick: Tick };
  const shown: Shown = { particles: null, lines: 0, tick: null };
  const target: MotionScreen = {
    setSolved: () => undefined,
    setStreamlines: (lines) => void (shown.lines = lines.length),
    setParticles: (p) => void (shown.particles = p ? p.map((x) => [...x]) : null),
    setAnimation: (tick) => void (shown.tick = tick),
  };
  return { shown, target };
}

describe('DynamicsPlayer', () => {
  it('steps, resets and seeks the frames of a run', () => {
    const { shown, target } = screen();
    const player = new DynamicsPlayer(target, () => 0);
    player.loadRun(run(), SCENERY);
    expect(player.state).toMatchObject({ source: 'run', frame: 0, frames: 3, energy: 0.5 });
    expect(shown.particles).toEqual([[-1, 0]]);
    expect(shown.lines).toBeGreaterThan(0);
    player.step();
    expect(player.state.frame).toBe(1);
    expect(shown.particles).toEqual([[-0.5, 0]]);
    player.step();
    player.step();
    expect(player.state.frame).toBe(2);
    player.reset();
    expect(player.state.frame).toBe(0);
    player.seekFrame(7);
    expect(player.state.frame).toBe(2);
  });

  it('plays in real time on its clock and stops at the end', () => {
    const { shown, target } = screen();
    let now = 0;
    const player = new DynamicsPlayer(target, () => now);
    player.loadRun(run(), SCENERY);
    player.play();
    expect(player.state.playing).toBe(true);
    const tick = shown.tick!;
    tick();
    now += 200;
    tick();
    now += 200;
    tick();
    expect(player.state.frame).toBe(0); // 0.4 s: before the frame at 0.5
    now += 200;
    tick();
    expect(player.state.frame).toBe(1);
    for (let k = 0; k < 5; k++) {
      now += 200;
      tick();
    }
    expect(player.state).toMatchObject({ frame: 2, playing: false });
    expect(shown.tick).toBeNull();
    player.play(); // from the end, playing starts over
    expect(player.state).toMatchObject({ frame: 0, playing: true });
    player.pause();
    expect(player.state.playing).toBe(false);
  });

  it('scrubs keyframes, wraps a looping timeline and clears', () => {
    const { shown, target } = screen();
    let now = 0;
    const player = new DynamicsPlayer(target, () => now);
    const timeline = timelineOf(readExample('timeline_2d.json')) as TimelineDoc;
    player.loadTimeline(timeline, SCENERY);
    expect(player.state).toMatchObject({ source: 'timeline', time: 0, start: 0, end: 2 });
    player.seekTime(1);
    const eddy = player.shownParticles();
    expect(eddy.find((p) => p.sigma === 0.6)).toBeDefined(); // the key at t = 1 exactly
    player.seekTime(2.5);
    expect(player.state.time).toBeCloseTo(0.5, 12);
    player.play();
    shown.tick!();
    now += 250;
    shown.tick!();
    expect(player.state.time).toBeCloseTo(0.75, 12);
    player.clear();
    expect(player.state.source).toBeNull();
    expect(shown.particles).toBeNull();
    expect(shown.tick).toBeNull();
  });

  it("previews a stroke's dots, then goes back to the motion's own or none", () => {
    const { shown, target } = screen();
    const player = new DynamicsPlayer(target, () => 0);
    player.preview([[1, 1], [2, 2]]);
    expect(shown.particles).toEqual([[1, 1], [2, 2]]);
    player.preview(null);
    expect(shown.particles).toBeNull();
    player.loadRun(run(), SCENERY);
    player.step();
    player.preview([[3, 3]]);
    expect(shown.particles).toEqual([[3, 3]]);
    expect(player.state).toMatchObject({ source: 'run', frame: 1 });
    player.preview(null);
    expect(shown.particles).toEqual([[-0.5, 0]]);
  });
});
