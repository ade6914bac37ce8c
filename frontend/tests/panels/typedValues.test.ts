// @vitest-environment jsdom
import { describe, expect, it } from 'vitest';
import { AddElementCommand } from '../../src/model/commands/addElement';
import { AddParticleCommand } from '../../src/model/commands/addParticle';
import { EditorDocument, emptyScene, type JetfieldScene } from '../../src/model/document';
import { History } from '../../src/model/history';
import { GeneratorPanel } from '../../src/panels/generatorPanel';
import { InspectorPanel } from '../../src/panels/inspectorPanel';

/** The panels rebuild in a queued microtask (queueMicrotask): awaiting one lets it run. */
const rebuilt = () => Promise.resolve();

function row(el: HTMLElement, label: string): HTMLElement {
  const found = [...el.querySelectorAll<HTMLElement>('.tp-lblv')].find(
    (r) => r.querySelector('.tp-lblv_l')?.textContent === label,
  );
  if (!found) throw new Error(`no field ${label}`);
  return found;
}

const input = (el: HTMLElement, label: string) =>
  row(el, label).querySelector('input.tp-txtv_i') as HTMLInputElement;

function type(el: HTMLElement, label: string, text: string): void {
  const field = input(el, label);
  field.value = text;
  field.dispatchEvent(new Event('change', { bubbles: true }));
}

/** The message shown right below the field labelled `label` ('' when none). */
function messageOf(el: HTMLElement, label: string): string {
  const next = row(el, label).nextElementSibling;
  return next?.classList.contains('field-message') ? (next.textContent ?? '') : '';
}

/** An inspector on one selected free 2D particle with momentum (0.123456, -0.987654). */
async function inspected(bounds?: JetfieldScene['bounds'], sigma = 0.5) {
  const doc = new EditorDocument(emptyScene(2, bounds));
  const history = new History();
  const el = document.body.appendChild(document.createElement('div'));
  new InspectorPanel(el, doc, history);
  const add = new AddParticleCommand(doc, {
    position: [0, 0],
    sigma,
    order: 0,
    momentum: [0.123456, -0.987654],
  });
  history.execute(add);
  doc.select({ particles: [add.key] });
  await rebuilt();
  return { doc, history, el };
}

describe('values typed in the inspector', () => {
  it('are stored exactly as typed, not offset from the rounded display', async () => {
    const { doc, el } = await inspected();
    expect(input(el, 'vx').value).toBe('0.123456');
    type(el, 'vx', '0.5');
    expect(doc.scene.particles[0].momentum).toEqual([0.5, -0.987654]);
    type(el, 'vy', '2');
    expect(doc.scene.particles[0].momentum).toEqual([0.5, 2]);
    type(el, 'sigma', '0.777');
    expect(doc.scene.particles[0].sigma).toBe(0.777);
    expect(input(el, 'sigma').value).toBe('0.777');
  });

  it('accept a sigma beyond the slider and keep it when the panel refreshes', async () => {
    const { doc, el, history } = await inspected();
    type(el, 'sigma', '1e9');
    expect(doc.scene.particles[0].sigma).toBe(1e9);
    type(el, 'sigma', '1e-9');
    expect(doc.scene.particles[0].sigma).toBe(1e-9);
    type(el, 'vx', '0.25'); // a refresh of every field
    expect(doc.scene.particles[0].sigma).toBe(1e-9);
    expect(history.undoCount).toBe(4);
  });

  it('refuse sigma <= 0 and text with a message next to the field, value unchanged', async () => {
    const { doc, el } = await inspected();
    for (const text of ['-1', '0', 'abc']) {
      type(el, 'sigma', text);
      expect(doc.scene.particles[0].sigma).toBe(0.5);
      expect(input(el, 'sigma').value).toBe('0.5');
      expect(messageOf(el, 'sigma')).toMatch(/sigma .*(greater than 0|not a number); kept 0\.5/);
    }
    type(el, 'sigma', '0.7');
    expect(doc.scene.particles[0].sigma).toBe(0.7);
    expect(messageOf(el, 'sigma')).toBe('');
  });

  it("follow the scene: sigma's slider reaches the box diagonal, typing 10 stores 10", async () => {
    const { doc, el } = await inspected({ min: [0, 0], max: [100, 100] }, 6.25);
    expect(input(el, 'sigma').value).toBe('6.25');
    type(el, 'sigma', '10');
    expect(doc.scene.particles[0].sigma).toBe(10);
    const knob = row(el, 'sigma').querySelector('.tp-sldv_k') as HTMLElement;
    // the knob sits at 10 / (diagonal - diagonal / 1000) of the track
    const fraction = (10 - Math.SQRT2 / 10) / (100 * Math.SQRT2 - Math.SQRT2 / 10);
    expect(parseFloat(knob.style.width)).toBeCloseTo(fraction * 100, 3);
  });
});

describe('values typed in the generator panel', () => {
  it('store typed values exactly on the selected element, with messages for refusals', async () => {
    const doc = new EditorDocument(emptyScene(2));
    const history = new History();
    const el = document.body.appendChild(document.createElement('div'));
    new GeneratorPanel(el, doc, history, {
      onDrawCurve: () => undefined,
      onFinishCurve: () => undefined,
      onError: () => undefined,
    });
    const add = new AddElementCommand(doc, {
      id: 'c',
      type: 'circle',
      order: 0,
      center: [0.123456, 0],
      radius: 1,
      sampling: { count: 8 },
      sigma: 0.5,
      speed: 1,
    });
    history.execute(add);
    doc.select({ elements: [add.key] });
    await rebuilt();
    type(el, 'sigma start', '0.777');
    type(el, 'center x', '0.5');
    type(el, 'speed', '1.234567');
    const circle = doc.scene.elements[0] as { sigma: number; center: number[]; speed: number };
    expect(circle.sigma).toBe(0.777);
    expect(circle.center).toEqual([0.5, 0]);
    expect(circle.speed).toBe(1.234567);
    type(el, 'count', '2.5');
    expect(messageOf(el, 'count')).toMatch(/whole number/);
    type(el, 'radius', '-1');
    expect(messageOf(el, 'radius')).toMatch(/greater than 0/);
    expect(doc.scene.elements[0]).toMatchObject({ radius: 1, sampling: { count: 8 } });
  });
});
