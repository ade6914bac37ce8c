// @vitest-environment jsdom
import { describe, expect, it, vi } from 'vitest';
import { DynamicsClient } from '../../src/api/dynamicsClient';
import { BrushRecorder } from '../../src/app/brushRecorder';
import { DynamicsPlayer, type MotionScreen } from '../../src/app/dynamicsPlayer';
import { brushMu } from '../../src/model/brushJet';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { History } from '../../src/model/history';
import { timelineOf } from '../../src/model/keyframes';
import { TimelinePanel } from '../../src/panels/timelinePanel';

/** Three frames, 0.5 apart, of one particle moving right. */
const RUN = {
  t: [0, 0.5, 1],
  q: [[[-1, 0]], [[-0.5, 0]], [[0, 0]]],
  p: [[[1, 0]], [[1, 0]], [[1, 0]]],
  mu: [[[[0, 0], [0, 0]]], [[[0, 0], [0, 0]]], [[[0, 0], [0, 0]]]],
  energy: [0.5, 0.5, 0.5],
  sigma: 0.5,
  a: 1,
  blend: 0,
  energySummary: { start: 0.5, end: 0.5, relativeDrift: 0 },
  warnings: [],
};
const DESIGNED = [{ position: [0, 2], momentum: [1, 0], sigma: 0.5 }];

const pointer = (type: string, x: number) =>
  Object.assign(new Event(type, { bubbles: true, cancelable: true }), { clientX: x, clientY: 0 });

/** A panel over an empty 2D scene with a player on a recorded screen and the server answering. */
function motionPanel() {
  const editor = new EditorDocument(emptyScene(2));
  const history = new History();
  let now = 0;
  const screen = { tick: null as (() => void) | null, dots: null as number[][] | null };
  const target: MotionScreen = {
    setSolved: () => undefined,
    setStreamlines: () => undefined,
    setParticles: (p) => void (screen.dots = p ? p.map((x) => [...x]) : null),
    setAnimation: (tick) => void (screen.tick = tick),
  };
  const player = new DynamicsPlayer(target, () => now);
  const requests: Record<string, unknown>[] = [];
  const client = new DynamicsClient({
    fetch: async (_url, init) => {
      requests.push(JSON.parse(String(init?.body)));
      return new Response(JSON.stringify(RUN), { headers: { 'content-type': 'application/json' } });
    },
  });
  const messages: [string, string][] = [];
  const viewport = document.body.appendChild(document.createElement('div'));
  let drawn = 0;
  let nowStroke = 0;
  const panel = new TimelinePanel(document, editor, history, player, client, {
    notify: (message, kind = 'info') => void messages.push([kind, message]),
    brush: (onStroke, onDraw) =>
      new BrushRecorder(viewport, { clientToPlane: (x) => [x / 100, 0] }, onStroke,
        () => nowStroke, (samples) => ((drawn = samples.length), onDraw(samples))),
  });  // prettier-ignore
  document.body.append(panel.element);
  panel.setDesigned(DESIGNED);
  const el = panel.element;
  const byId = <T extends HTMLElement>(id: string) =>
    el.querySelector(`[data-testid="${id}"]`) as T;
  const click = (id: string) => byId<HTMLButtonElement>(id).click();
  const set = (id: string, value: string, event = 'change') => {
    const input = byId<HTMLInputElement>(id);
    input.value = value;
    input.dispatchEvent(new Event(event, { bubbles: true }));
  };
  /** A drag of the viewport along +x, 50 ms a sample. */
  const stroke = (samples: number) => {
    const at = (k: number) => 20 * k;
    viewport.dispatchEvent(pointer('pointerdown', at(0)));
    for (let k = 1; k < samples; k++) {
      nowStroke += 50;
      viewport.dispatchEvent(pointer(k === samples - 1 ? 'pointerup' : 'pointermove', at(k)));
    }
  };
  const tick = (ms: number) => {
    now += ms;
    screen.tick?.();
  };
  return {
    editor, history, player, el, screen, viewport, requests, messages, byId, click, set, stroke,
    tick, drawn: () => drawn,
  };  // prettier-ignore
}

describe('TimelinePanel: the dynamics player', () => {
  it('Run dynamics sends the duration, steps and blend, then shows the run', async () => {
    const m = motionPanel();
    expect(m.el.dataset.source).toBe('none');
    expect(m.byId<HTMLInputElement>('motion-frame').disabled).toBe(true);
    m.set('motion-duration', '1');
    m.set('motion-steps', '2');
    m.set('motion-blend', '0.25');
    m.click('motion-run');
    await vi.waitFor(() => expect(m.el.dataset.source).toBe('run'));
    expect(m.requests[0]).toMatchObject({ duration: 1, steps: 2, blend: 0.25 });
    expect(m.el.dataset).toMatchObject({ frames: '3', frame: '0', playing: 'false' });
    expect(m.byId('motion-readout').textContent).toContain('energy 0.500');
    expect(m.messages.at(-1)).toEqual(['info', '3 frames; energy drift 0.00e+0']);
  });

  it('Play, Pause, Step and Reset drive the player; the frame slider seeks', async () => {
    const m = motionPanel();
    m.click('motion-run');
    await vi.waitFor(() => expect(m.el.dataset.source).toBe('run'));
    m.click('motion-step');
    expect(m.el.dataset.frame).toBe('1');
    expect(m.screen.dots).toEqual([[-0.5, 0]]);
    m.click('motion-reset');
    expect(m.el.dataset.frame).toBe('0');
    m.click('motion-play');
    expect(m.el.dataset.playing).toBe('true');
    m.tick(0);
    for (let k = 0; k < 3; k++) m.tick(200); // 0.6 s: past the frame at 0.5
    expect(m.el.dataset.frame).toBe('1');
    expect(m.byId('motion-readout').textContent).toContain('(playing)');
    m.click('motion-pause');
    expect(m.el.dataset.playing).toBe('false');
    expect(m.screen.tick).toBeNull();
    // the slider follows the player and seeks it
    const slider = m.byId<HTMLInputElement>('motion-frame');
    expect([slider.min, slider.max, slider.value, slider.disabled]).toEqual(['0', '2', '1', false]);
    m.set('motion-frame', '2', 'input');
    expect(m.el.dataset.frame).toBe('2');
    expect(m.screen.dots).toEqual([[0, 0]]);
    m.click('motion-reset');
    expect(slider.value).toBe('0');
  });

  it('Add key keys the designed state; the slider scrubs the keys by time', () => {
    const m = motionPanel();
    m.set('key-time', '0');
    m.click('key-add');
    m.set('key-time', '2');
    m.click('key-add');
    expect(m.el.dataset.keys).toBe('2');
    m.click('key-play');
    expect(m.el.dataset).toMatchObject({ source: 'timeline', playing: 'true' });
    m.click('motion-pause');
    const slider = m.byId<HTMLInputElement>('motion-frame');
    expect([slider.min, slider.max]).toEqual(['0', '2']);
    m.set('motion-frame', '1.5', 'input');
    expect(Number(m.el.dataset.time)).toBe(1.5);
    m.history.undo();
    expect(m.el.dataset.keys).toBe('1');
  });
});

describe('TimelinePanel: the brush', () => {
  it('a 1-jet with a template and a scatter: the keys carry the mu and the particles', () => {
    const m = motionPanel();
    m.set('brush-blend', '1');
    m.set('brush-sigma', '0.4');
    expect(m.byId<HTMLSelectElement>('brush-template').disabled).toBe(true);
    m.set('brush-particle', '1-jet');
    expect(m.byId<HTMLSelectElement>('brush-template').disabled).toBe(false);
    m.set('brush-template', 'spin-cw');
    m.set('brush-strength', '2');
    m.set('brush-scatter', '3');
    m.set('brush-radius', '0.25');
    m.set('brush-seed', '5');
    m.click('brush-arm');
    m.stroke(12);
    expect(m.drawn()).toBe(12);
    const timeline = timelineOf(m.editor.scene)!;
    expect(m.el.dataset.source).toBe('timeline');
    const ids = timeline.keys[0].particles.map((p) => p.id);
    expect(ids).toEqual(['p0', 'brush', 'scatter0', 'scatter1', 'scatter2']);
    const scenery = { dim: 2 as const, a: 1 };
    const mu = brushMu({ kind: '1-jet', template: 'spin-cw', strength: 2 }, 0.4, scenery)!([1, 0]);
    for (const key of timeline.keys) expect(key.particles[1].mu).toEqual(mu);
    const [first, last] = [timeline.keys[0], timeline.keys.at(-1)!];
    for (const j of [2, 3, 4]) {
      const p = first.particles[j].position;
      expect(Math.hypot(p[0] - first.particles[1].position[0], p[1])).toBeLessThanOrEqual(0.25);
      expect(last.particles[j].momentum).not.toEqual(first.particles[j].momentum);
    }
    expect(m.messages.at(-1)![1]).toContain('moving 4 particles');
  });

  it('shows the stroke\'s particles as dots while it is drawn, and names a bad option', () => {
    const m = motionPanel();
    m.set('brush-scatter', '2');
    m.click('brush-arm');
    m.viewport.dispatchEvent(pointer('pointerdown', 0));
    expect(m.screen.dots).toHaveLength(3); // the brushed particle and two scattered
    expect(m.el.dataset.strokeParticles).toBe('3');
    m.set('brush-scatter', '1.5');
    m.click('brush-arm');
    m.stroke(4);
    expect(m.messages.at(-1)).toEqual([
      'error', 'Scatter N must be a whole number from 0 to 64, got 1.5',
    ]);  // prettier-ignore
    expect(timelineOf(m.editor.scene)).toBeNull();
  });
});
