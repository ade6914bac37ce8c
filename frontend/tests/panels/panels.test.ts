// @vitest-environment jsdom
import { describe, expect, it } from 'vitest';
import { AddParticleCommand } from '../../src/model/commands/addParticle';
import { EditorDocument, emptyScene, type Particle } from '../../src/model/document';
import { History } from '../../src/model/history';
import { GeneratorPanel } from '../../src/panels/generatorPanel';
import { InspectorPanel } from '../../src/panels/inspectorPanel';
import { ScenePanel } from '../../src/panels/scenePanel';
import { MoveParticlesCommand } from '../../src/model/commands/moveParticles';
import { SetKernelACommand } from '../../src/model/commands/setKernelA';

const root = () => document.body.appendChild(document.createElement('div'));
/** The panels rebuild in a queued microtask (queueMicrotask): awaiting one lets it run. */
const rebuilt = () => Promise.resolve();

/** The text input of the Tweakpane row labelled `label`. */
function input(el: HTMLElement, label: string): HTMLInputElement {
  const row = [...el.querySelectorAll('.tp-lblv')].find(
    (r) => r.querySelector('.tp-lblv_l')?.textContent === label,
  );
  if (!row) throw new Error(`no field ${label}`);
  return row.querySelector('input.tp-txtv_i, select') as HTMLInputElement;
}

function commit(el: HTMLInputElement, value: string): void {
  el.value = value;
  el.dispatchEvent(new Event('change', { bubbles: true }));
}

/** An inspector showing one selected 2D 0-jet (sigma 0.5). */
async function inspectedParticle() {
  const doc = new EditorDocument(emptyScene(2));
  const history = new History();
  const el = root();
  new InspectorPanel(el, doc, history);
  const add = new AddParticleCommand(doc, {
    position: [0, 0],
    sigma: 0.5,
    order: 0,
    momentum: [1, 0],
  });
  history.execute(add);
  doc.select({ particles: [add.key] });
  await rebuilt();
  return { doc, history, el };
}

/** A scene panel over an empty 2D scene. */
function scenePanel() {
  const doc = new EditorDocument(emptyScene(2));
  const history = new History();
  const el = root();
  new ScenePanel(el, doc, history, {
    onNew: () => undefined,
    onPlaneZ: () => undefined,
    onShowFrames: () => undefined,
    onError: () => undefined,
  });
  return { doc, history, el };
}

/** Step a Tweakpane number field with the arrow key: two steps while held, the last on key up. */
function stepWithArrow(field: HTMLInputElement, key: 'ArrowUp' | 'ArrowDown'): void {
  for (const type of ['keydown', 'keydown', 'keyup'])
    field.dispatchEvent(new KeyboardEvent(type, { key, bubbles: true }));
}

describe('panels', () => {
  it('the inspector edits the selected particle as commands, one undo step per edit', async () => {
    const { doc, history, el } = await inspectedParticle();
    commit(input(el, 'sigma'), '0.8');
    expect(doc.scene.particles[0].sigma).toBe(0.8);
    expect(history.undoCount).toBe(2);
    history.undo();
    expect(doc.scene.particles[0].sigma).toBe(0.5);
  });

  it(
    'the generator panel adds a helix from its form, then edits the selected ' + 'element',
    async () => {
      const doc = new EditorDocument(emptyScene(3));
      const history = new History();
      const el = root();
      new GeneratorPanel(el, doc, history, {
        onDrawCurve: () => undefined,
        onFinishCurve: () => undefined,
        onError: (m) => {
          throw new Error(m);
        },
      });
      await rebuilt();
      commit(input(el, 'radius'), '0.5');
      [...el.querySelectorAll('button')].find((b) => b.textContent === 'Add helix')!.click();
      expect(doc.scene.elements).toHaveLength(1);
      const helix = doc.scene.elements[0];
      expect(helix.type === 'helix' && helix.radius).toBe(0.5);
      await rebuilt();
      commit(input(el, 'turns'), '3');
      const edited = doc.scene.elements[0];
      expect(edited.type === 'helix' && edited.turns).toBe(3);
      expect(history.undoCount).toBe(2);
    },
  );

  it(
    'the scene panel follows the kernel and box, and leaves its DOM alone for other changes (a ' +
      'drag)',
    async () => {
      const { doc, history, el } = scenePanel();
      const add = new AddParticleCommand(doc, {
        position: [0, 0],
        sigma: 0.5,
        order: 0,
        momentum: [1, 0],
      });
      history.execute(add);
      await rebuilt();
      const note = el.querySelector('.kernel-note')!;
      expect(note.textContent).toMatch(/^a = 1: divergence-free/);
      let mutations = 0;
      new MutationObserver((list) => (mutations += list.length)).observe(el, {
        subtree: true,
        childList: true,
        characterData: true,
        attributes: true,
      });
      for (let k = 1; k <= 3; k += 1)
        history.execute(new MoveParticlesCommand(doc, [add.key], [[0, 0]], [[0.1 * k, 0]]));
      await rebuilt();
      expect(mutations).toBe(0);
      history.execute(new SetKernelACommand(doc, 0));
      await rebuilt();
      expect(note.textContent).toMatch(/^a = 0: plain Gaussian/);
      expect(input(el, 'kernel a').value).toBe('0');
      history.undo();
      await rebuilt();
      expect(note.textContent).toMatch(/^a = 1/);
      expect(input(el, 'kernel a').value).toBe('1');
    },
  );

  it(
    'a slider stepped from the keyboard makes gesture steps while the key is held, and its last ' +
      'step an ordinary change (one undo step)',
    async () => {
      const { doc, history, el } = scenePanel();
      await rebuilt();
      const steps: boolean[] = [];
      doc.events.on('changed', ({ gestureStep }) => steps.push(gestureStep));
      // Tweakpane's text field beside the slider: arrow keys step the value (last on key up)
      stepWithArrow(input(el, 'kernel a'), 'ArrowDown');
      await rebuilt();
      expect(steps.length).toBeGreaterThanOrEqual(2);
      expect(steps.slice(0, -1).every((s) => s)).toBe(true);
      expect(steps.at(-1)).toBe(false);
      expect(doc.scene.kernel.a).toBeLessThan(1);
      expect(history.undoCount).toBe(1);
    },
  );

  it("the inspector's sigma, stepped with the arrow keys, makes gesture steps too", async () => {
    const { doc, history, el } = await inspectedParticle();
    const steps: boolean[] = [];
    doc.events.on('changed', ({ gestureStep }) => steps.push(gestureStep));
    stepWithArrow(input(el, 'sigma'), 'ArrowUp');
    await rebuilt();
    expect(steps.slice(0, -1).every((s) => s) && steps.length >= 2).toBe(true);
    expect(steps.at(-1)).toBe(false);
    expect(doc.scene.particles[0].sigma).toBeGreaterThan(0.5);
    expect(history.undoCount).toBe(2); // the add, and the stepped sigma as one step
  });

  it('the generator panel bakes the selected element into its particles, and warns of gaps',
    async () => {
      const doc = new EditorDocument(emptyScene(2));
      const history = new History();
      const el = root();
      const errors: string[] = [];
      const solved = [
        { position: [1, 0], sigma: 0.5, order: 0, momentum: [0, 1], element: 'circle' },
        { position: [-1, 0], sigma: 0.5, order: 0, momentum: [0, -1], element: 'circle' },
      ] as Particle[];
      new GeneratorPanel(el, doc, history, {
        onDrawCurve: () => undefined,
        onFinishCurve: () => undefined,
        onError: (m) => errors.push(m),
        solvedOf: () => solved,
      });
      await rebuilt();
      commit(input(el, 'generator'), 'circle');
      await rebuilt();
      const gap = el.querySelector('.generator-gap-warning')!;
      expect(gap.textContent).toBe('');
      commit(input(el, 'spacing'), '1');
      expect(gap.textContent).toMatch(/^particles 1 apart are 2 sigma: the flow breaks/);
      commit(input(el, 'spacing'), '0.4');
      expect(gap.textContent).toBe('');
      [...el.querySelectorAll('button')].find((b) => b.textContent === 'Add circle')!.click();
      await rebuilt();
      [...el.querySelectorAll('button')].find((b) => b.textContent === 'Bake into particles')!
        .click();
      expect(errors).toEqual([]);
      expect(doc.scene.elements).toHaveLength(0);
      expect(doc.scene.particles.map((p) => p.position)).toEqual([
        [1, 0],
        [-1, 0],
      ]);
      expect(history.undoCount).toBe(2);
    });
});

