// @vitest-environment jsdom
import { describe, expect, it } from 'vitest';
import { Autosave, type StorageLike } from '../../src/model/autosave';
import { AddParticleCommand } from '../../src/model/commands/addParticle';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { matrixFromTerms, removeTrace, termsFromTable3D } from '../../src/model/gradients';
import {
  decomposeTable3D,
  type Table3DWeights,
  WeightMemory,
  zeroWeights,
} from '../../src/model/gradientWeights';
import { History } from '../../src/model/history';
import { InspectorPanel } from '../../src/panels/inspectorPanel';

const weightsOf = (w: Partial<Table3DWeights>): Table3DWeights => ({ ...zeroWeights(), ...w });
const matrixOf = (w: Table3DWeights) => removeTrace(matrixFromTerms(3, termsFromTable3D(w))).matrix;

describe('decomposeTable3D', () => {
  it('gives weights that sum back to the trace-free part of any matrix', () => {
    const m = [
      [0.3, -1.2, 0.5],
      [0.7, 0.4, -0.1],
      [0.2, 0.9, 0.8],
    ];
    const back = matrixOf(decomposeTable3D(m));
    const want = removeTrace(m).matrix;
    back.forEach((row, i) => row.forEach((x, l) => expect(x).toBeCloseTo(want[i][l], 12)));
  });

  it('reads a pure rotation back as that rotation', () => {
    expect(decomposeTable3D(matrixOf(weightsOf({ Ry: 1.5 })))).toEqual(weightsOf({ Ry: 1.5 }));
  });
});

describe('WeightMemory', () => {
  it('recalls the weights that made the current matrix, and decomposes otherwise', () => {
    const memory = new WeightMemory();
    // Sxz and Sxy - Syz give the same matrix: only the memory knows which one was typed
    const typed = weightsOf({ Sxz: 1, Rz: 0.5 });
    memory.remember('p1', typed, matrixOf(typed));
    expect(memory.recall('p1', matrixOf(typed))).toEqual(typed);
    const other = matrixOf(weightsOf({ Rx: 2 }));
    expect(memory.recall('p1', other)).toEqual(decomposeTable3D(other));
    expect(memory.recall('p2', matrixOf(typed))).toEqual(decomposeTable3D(matrixOf(typed)));
  });

  it('keeps earlier entries, so an undo to an older matrix shows its weights again', () => {
    const memory = new WeightMemory();
    const first = weightsOf({ Sxz: 1 });
    const second = weightsOf({ Sxz: 1, Sh2: 0.3 });
    memory.remember('p1', first, matrixOf(first));
    memory.remember('p1', second, matrixOf(second));
    expect(memory.recall('p1', matrixOf(first))).toEqual(first);
    expect(memory.recall('p1', matrixOf(second))).toEqual(second);
  });

  it('round-trips through JSON by scene order, skipping malformed entries', () => {
    const memory = new WeightMemory();
    const typed = weightsOf({ Sxz: 1 });
    memory.remember('p2', typed, matrixOf(typed));
    const json = JSON.parse(JSON.stringify(memory.toJSON(['p1', 'p2'])));
    const again = new WeightMemory();
    expect(again.restore(json, ['q1', 'q2'])).toBe(1);
    expect(again.recall('q2', matrixOf(typed))).toEqual(typed);
    expect(again.restore([[{ weights: { Sxy: 'x' }, matrix: [[1]] }], 'junk'], ['q1', 'q2'])).toBe(
      0,
    );
    expect(again.restore('nonsense', ['q1'])).toBe(0);
  });
});

class MemoryStorage implements StorageLike {
  readonly data = new Map<string, string>();
  getItem(key: string) {
    return this.data.get(key) ?? null;
  }
  setItem(key: string, value: string) {
    this.data.set(key, value);
  }
  removeItem(key: string) {
    this.data.delete(key);
  }
}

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

function setup(memory: WeightMemory) {
  const doc = new EditorDocument(emptyScene(3));
  const history = new History();
  const el = document.body.appendChild(document.createElement('div'));
  new InspectorPanel(el, doc, history, memory);
  const make = (x: number) =>
    new AddParticleCommand(doc, {
      position: [x, 0, 0],
      sigma: 0.5,
      order: 1,
      targetVelocity: [0, 0, 0],
      targetGradient: [
        [0, 0, 0],
        [0, 0, 0],
        [0, 0, 0],
      ],
    });
  const a = make(0);
  const b = make(1);
  history.execute(a);
  history.execute(b);
  return { doc, history, el, a: a.key, b: b.key };
}

describe('the inspector keeps the typed Table 4.1 weights', () => {
  it('across selecting another particle and back, and across an autosave reload', async () => {
    const memory = new WeightMemory();
    const { doc, el, a, b } = setup(memory);
    const storage = new MemoryStorage();
    const save = new Autosave(doc, storage, { delayMs: 0, sidecar: memory.asSidecar() });
    doc.select({ particles: [a] });
    await rebuilt();
    commit(input(el, 'Sxz (scale x / z)'), '1');
    commit(input(el, 'Rz (rotate about z)'), '0.5');
    expect(doc.particle(a).targetGradient).toEqual(matrixOf(weightsOf({ Sxz: 1, Rz: 0.5 })));
    doc.select({ particles: [b] });
    await rebuilt();
    expect(Number(input(el, 'Sxz (scale x / z)').value)).toBe(0);
    doc.select({ particles: [a] });
    await rebuilt();
    expect(Number(input(el, 'Sxz (scale x / z)').value)).toBe(1);
    expect(Number(input(el, 'Sxy (scale x / y)').value)).toBe(0);
    expect(Number(input(el, 'Rz (rotate about z)').value)).toBe(0.5);

    // saved beside the scene, read back into a fresh editor (new keys)
    save.flush();
    expect(storage.getItem('jetfield.scene.editor')).not.toBeNull();
    const memory2 = new WeightMemory();
    const doc2 = new EditorDocument(emptyScene(3));
    const el2 = document.body.appendChild(document.createElement('div'));
    new InspectorPanel(el2, doc2, new History(), memory2);
    expect(new Autosave(doc2, storage, { sidecar: memory2.asSidecar() }).restore().status).toBe(
      'restored',
    );
    doc2.select({ particles: [doc2.state.particleKeys[0]] });
    await rebuilt();
    expect(Number(input(el2, 'Sxz (scale x / z)').value)).toBe(1);
    expect(Number(input(el2, 'Sxy (scale x / y)').value)).toBe(0);
  });

  it('after an undo shows weights that sum to the matrix on screen', async () => {
    const memory = new WeightMemory();
    const { doc, history, el, a } = setup(memory);
    doc.select({ particles: [a] });
    await rebuilt();
    commit(input(el, 'Sxz (scale x / z)'), '1');
    commit(input(el, 'Sh1 (shear x by y)'), '0.4');
    history.undo();
    await rebuilt();
    expect(Number(input(el, 'Sxz (scale x / z)').value)).toBe(1);
    expect(Number(input(el, 'Sh1 (shear x by y)').value)).toBe(0);
  });

  it('2D spin / stretch / shear read back the same after re-selection', async () => {
    const doc = new EditorDocument(emptyScene(2));
    const history = new History();
    const el = document.body.appendChild(document.createElement('div'));
    new InspectorPanel(el, doc, history);
    const make = (x: number) =>
      new AddParticleCommand(doc, {
        position: [x, 0],
        sigma: 0.5,
        order: 1,
        targetVelocity: [0, 0],
        targetGradient: [
          [0, 0],
          [0, 0],
        ],
      });
    const a = make(0);
    const b = make(1);
    history.execute(a);
    history.execute(b);
    doc.select({ particles: [a.key] });
    await rebuilt();
    commit(input(el, 'spin rate'), '2');
    commit(input(el, 'stretch'), '0.3');
    commit(input(el, 'shear'), '-0.4');
    doc.select({ particles: [b.key] });
    await rebuilt();
    doc.select({ particles: [a.key] });
    await rebuilt();
    expect(
      [input(el, 'spin rate'), input(el, 'stretch'), input(el, 'shear')].map((i) =>
        Number(i.value),
      ),
    ).toEqual([2, 0.3, -0.4]);
  });
});
