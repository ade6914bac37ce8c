/**
 * The particle inspector (Tweakpane): order, sigma, mode, velocity (momentum when free, target
 * velocity when constrained), and for 1-jets the gradient: spin / stretch / shear in 2D, the
 * Table 4.1 weights in 3D, and the raw matrix for experts (its trace is removed, and said so).
 * The 3D weights the user typed are kept per particle in a WeightMemory (they are not part of
 * the scene), so selecting another particle and coming back shows them again.
 * A generated particle (picked in the view, interaction/generatedPick.ts) is shown read-only,
 * its element named, with "Bake into particles" (interaction/bakeElement.ts).
 */
import { Pane } from 'tweakpane';
import type { EditorDocument, Particle } from '../model/document';
import { SetParticlePropertyCommand } from '../model/commands/setParticleProperty';
import {
  controlsFromMatrix2D,
  describeTraceRemoval,
  matrixFromControls2D,
  matrixFromTerms,
  removeTrace,
  TABLE_3D,
  termsFromTable3D,
} from '../model/gradients';
import { type Table3DWeights, WeightMemory, zeroWeights } from '../model/gradientWeights';
import type { History } from '../model/history';
import { type ParticleChange, particleMode } from '../model/particles';
import { bakeElement } from '../interaction/bakeElement';
import type { GeneratedPick, PickedParticle } from '../interaction/generatedPick';
import { button, h, replaceChildren } from '../view/dom';
import { bind, bindNumber, type NumberField, note, runEdit } from './paneTools';
import { formatNumber, sigmaRange } from './typedNumber';

interface Params {
  order: 0 | 1;
  sigma: number;
  mode: 'free' | 'constrained';
  vx: number;
  vy: number;
  vz: number;
  spin: number;
  stretch: number;
  shear: number;
  weights: Table3DWeights;
  m: number[][];
}

const AXES = ['vx', 'vy', 'vz'] as const;

export class InspectorPanel {
  private pane: Pane | null = null;
  private readonly paneRoot = document.createElement('div');
  private readonly traceNote: HTMLElement;
  private readonly emptyNote: HTMLElement;
  private readonly generatedView = document.createElement('div');
  private params: Params | null = null;
  private shape = '';
  private syncing = false;
  private buildQueued = false;
  private readonly stops: (() => void)[] = [];
  private fields: NumberField[] = [];

  constructor(
    root: HTMLElement,
    private readonly doc: EditorDocument,
    private readonly history: History,
    private readonly memory: WeightMemory = new WeightMemory(),
    private readonly pick: GeneratedPick | null = null,
  ) {
    root.setAttribute('aria-label', 'particle inspector');
    this.emptyNote = note(root, 'inspector-empty');
    root.appendChild(this.paneRoot);
    this.generatedView.className = 'generated-particle';
    root.appendChild(this.generatedView);
    this.traceNote = note(root, 'trace-note');
    this.stops.push(
      doc.events.on('changed', () => this.update()),
      doc.events.on('selectionChanged', () => this.update()),
    );
    if (pick) this.stops.push(pick.events.on('changed', () => this.update()));
    this.update();
  }

  dispose(): void {
    for (const stop of this.stops) stop();
    this.pane?.dispose();
  }

  private get keys(): string[] {
    // the selection is pruned after `changed`: skip keys that just went away
    const alive = this.doc.state.particleKeys;
    return this.doc.selection.particles.filter((k) => alive.includes(k));
  }

  private update(): void {
    const keys = this.keys;
    const pickedNow = keys.length === 0 ? (this.pick?.picked ?? null) : null;
    // the document may have dropped the element before the pick hears of it
    const alive = this.doc.state.elementKeys;
    const picked = pickedNow && alive.includes(pickedNow.elementKey) ? pickedNow : null;
    this.showGenerated(picked);
    if (keys.length === 0) {
      this.pane?.dispose();
      this.pane = null;
      this.shape = '';
      if (!picked) this.traceNote.textContent = '';
      this.emptyNote.textContent = picked
        ? ''
        : 'Select a particle to inspect it (V, then click); a generated one shows its values.';
      return;
    }
    const p = this.doc.particle(keys[0]);
    const dim = this.doc.scene.dim;
    const shape = `${keys.join(',')}|${p.order}|${particleMode(p)}|${dim}`;
    const fresh = this.read(keys[0], p, dim, shape === this.shape ? this.params : null);
    this.emptyNote.textContent =
      keys.length > 1 ? `${keys.length} particles selected: edits apply to all.` : '';
    if (shape !== this.shape || !this.pane || !this.params) {
      this.shape = shape;
      this.params = fresh;
      // rebuilt after the current Tweakpane event (a change of order or mode) has finished
      if (!this.buildQueued) {
        this.buildQueued = true;
        queueMicrotask(() => {
          this.buildQueued = false;
          if (this.keys.length > 0) this.build(this.doc.particle(this.keys[0]), this.doc.scene.dim);
        });
      }
      return;
    }
    const m = this.params.m;
    fresh.m.forEach((row, i) => row.forEach((x, l) => (m[i][l] = x)));
    Object.assign(this.params, fresh, { m });
    for (const field of this.fields) field.fit();
    this.syncing = true;
    this.pane.refresh();
    this.syncing = false;
  }

  /** The picked generated particle, read-only, with its element named; or nothing. */
  private showGenerated(picked: PickedParticle | null): void {
    if (!picked) {
      replaceChildren(this.generatedView);
      return;
    }
    const { particle: p, elementId, elementKey } = picked;
    const type = this.doc.element(elementKey).type;
    const vector = (v: readonly number[] | undefined) =>
      v ? v.map((x) => formatNumber(x)).join(', ') : '—';
    const rows: [string, string][] = [
      ['position', vector(p.position)],
      ['sigma', formatNumber(p.sigma)],
      ['order', `${p.order}-jet`],
      ['momentum p (solved)', vector(p.momentum)],
    ];
    if (p.mu) rows.push(['mu (solved)', p.mu.map((r) => `[${vector(r)}]`).join(' ')]);
    const doc = document;
    replaceChildren(
      this.generatedView,
      h(doc, 'h3', {}, 'Generated particle'),
      h(
        doc,
        'p',
        { class: 'panel-note generated-of' },
        `of element "${elementId}" (${type}), read-only`,
      ),
      h(
        doc,
        'dl',
        { class: 'generated-values' },
        ...rows.flatMap(([k, v]) => [h(doc, 'dt', {}, k), h(doc, 'dd', { 'data-value': k }, v)]),
      ),
      button(doc, 'Bake into particles', () => this.bake(elementKey), {
        title:
          `Replace "${elementId}" by its solved particles (free, same field) as one undo step, ` +
          'to tune them one by one',
      }),
    );
  }

  private bake(elementKey: string): void {
    try {
      const solved = this.pick?.particlesOf(elementKey) ?? [];
      const keys = bakeElement(this.doc, this.history, elementKey, solved);
      this.traceNote.textContent =
        `Baked into ${keys.length} particles (undo restores the element).`;
    } catch (error) {
      this.traceNote.textContent = (error as Error).message;
    }
  }

  private read(key: string, p: Particle, dim: 2 | 3, previous: Params | null): Params {
    const v = p.targetVelocity ?? p.momentum ?? [0, 0, 0];
    const m = (
      p.targetGradient ??
      p.mu ??
      (dim === 2
        ? [
            [0, 0],
            [0, 0],
          ]
        : [
            [0, 0, 0],
            [0, 0, 0],
            [0, 0, 0],
          ])
    ).map((r) => [...r]);
    const c = dim === 2 ? controlsFromMatrix2D(m) : { spin: 0, stretch: 0, shear: 0 };
    // the same object while the pane lives (its bindings hold it), refilled from the memory
    const weights = previous?.weights ?? zeroWeights();
    if (dim === 3) Object.assign(weights, this.memory.recall(key, m));
    return {
      order: p.order,
      sigma: p.sigma,
      mode: particleMode(p),
      vx: v[0],
      vy: v[1],
      vz: v[2] ?? 0,
      spin: c.spin,
      stretch: c.stretch,
      shear: c.shear,
      weights,
      m,
    };
  }

  private change(change: ParticleChange, last: boolean): void {
    try {
      runEdit(
        this.doc,
        this.history,
        () => this.history.execute(new SetParticlePropertyCommand(this.doc, this.keys, change)),
        last,
      );
    } catch (error) {
      this.traceNote.textContent = (error as Error).message;
      this.update(); // the fields show the document again
    }
  }

  private setMatrix(matrix: number[][], last: boolean): void {
    const removal = removeTrace(matrix);
    const field = this.params!.mode === 'free' ? 'mu' : 'targetGradient';
    this.change({ field, value: removal.matrix }, last);
    this.traceNote.textContent = describeTraceRemoval(removal);
  }

  /** Apply the table's weights, remembered first so the update that follows reads them back. */
  private setWeights(last: boolean): void {
    const weights = this.params!.weights;
    const matrix = removeTrace(matrixFromTerms(3, termsFromTable3D(weights))).matrix;
    for (const key of this.keys) this.memory.remember(key, weights, matrix);
    this.setMatrix(matrix, last);
  }

  private build(p: Particle, dim: 2 | 3): void {
    this.pane?.dispose();
    const params = this.params!;
    const pane = new Pane({
      container: this.paneRoot,
      title: this.keys.length > 1 ? 'Particles' : 'Particle',
    });
    this.pane = pane;
    const sync = () => this.syncing;
    this.fields = [];
    const number = (
      parent: Parameters<typeof bindNumber>[0],
      obj: object,
      key: string | number,
      params: Parameters<typeof bindNumber>[3],
      onChange: (value: number, last: boolean) => void,
    ) => this.fields.push(bindNumber(parent, obj, key as never, params, onChange, sync));
    bind(
      pane,
      params,
      'order',
      {
        label: 'order',
        options: { '0-jet': 0, '1-jet': 1 },
        tooltip: '0-jet: a velocity only; 1-jet: also a velocity gradient (spin, stretch, shear)',
      },
      (value) => this.change({ field: 'order', value }, true),
      sync,
    );
    number(
      pane,
      params,
      'sigma',
      {
        label: 'sigma',
        rule: { positive: true },
        range: () => sigmaRange(this.doc.scene.bounds),
        tooltip: 'Size of the particle (kernel width), drawn as the faint disc or sphere',
      },
      (value, last) => this.change({ field: 'sigma', value }, last),
    );
    bind(
      pane,
      params,
      'mode',
      {
        label: 'mode',
        options: {
          'free (momentum)': 'free',
          'constrained (targets)': 'constrained',
        },
        tooltip:
          'Free: you set the momentum. Constrained: you set the velocity (and gradient) the ' +
          'field ' +
          'must have here; the momentum is solved',
      },
      (value) => this.change({ field: 'mode', value }, true),
      sync,
    );
    const velocity = pane.addFolder({
      title: params.mode === 'free' ? 'Momentum p' : 'Target velocity',
    });
    const vector = () => AXES.slice(0, dim).map((a) => params[a]);
    for (const axis of AXES.slice(0, dim)) {
      number(velocity, params, axis, { label: axis }, (_v, last) =>
        this.change(
          {
            field: params.mode === 'free' ? 'momentum' : 'targetVelocity',
            value: vector(),
          },
          last,
        ),
      );
    }
    if (p.order === 1) {
      const gradient = pane.addFolder({
        title: params.mode === 'free' ? 'Matrix momentum mu' : 'Target gradient',
      });
      if (dim === 2) {
        const controls = () =>
          matrixFromControls2D({
            spin: params.spin,
            stretch: params.stretch,
            shear: params.shear,
          });
        const edited = (_v: number, last: boolean) => this.setMatrix(controls(), last);
        number(
          gradient,
          params,
          'spin',
          {
            label: 'spin rate',
            tooltip: 'Vorticity du_y/dx - du_x/dy (red dot: positive, blue: negative)',
          },
          edited,
        );
        number(gradient, params, 'stretch', { label: 'stretch' }, edited);
        number(gradient, params, 'shear', { label: 'shear' }, edited);
      } else {
        const table = gradient.addFolder({ title: 'Table 4.1 weights' });
        for (const row of TABLE_3D) {
          number(
            table,
            params.weights,
            row.name as keyof Table3DWeights,
            { label: `${row.name} (${row.label})` },
            (_v, last) => this.setWeights(last),
          );
        }
      }
      const raw = gradient.addFolder({
        title: 'Raw matrix (experts)',
        expanded: false,
      });
      for (let i = 0; i < dim; i++) {
        for (let l = 0; l < dim; l++) {
          number(
            raw,
            params.m[i],
            l,
            { label: `G${i}${l} du${'xyz'[i]}/d${'xyz'[l]}` },
            (_v, last) =>
              this.setMatrix(
                params.m.map((r) => [...r]),
                last,
              ),
          );
        }
      }
    }
  }
}
