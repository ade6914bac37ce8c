/**
 * Generators (Tweakpane): curve (drawn by clicking control points), circle, helix, grid, Poisson
 * fill, with sampling, sigma (constant or start → end), speed, frame, order and the gradient
 * template in the local frame. With no element selected the form describes the next one
 * ("Add"); with one selected, every edit applies to it as one undoable command.
 */
import { Pane } from 'tweakpane';
import type { EditorDocument, Element } from '../model/document';
import { AddElementCommand } from '../model/commands/addElement';
import { SetElementPropertyCommand } from '../model/commands/setElementProperty';
import { uniqueElementId } from '../model/commands/duplicate';
import { TABLE_3D } from '../model/gradients';
import type { History } from '../model/history';
import {
  changedKeys,
  defaultForm,
  elementFromForm,
  formFromElement,
  GENERATOR_TYPES,
  type GeneratorForm,
  type GeneratorType,
} from './generatorForm';
import { bind, type Container, note, runEdit } from './paneTools';

export interface GeneratorPanelOptions {
  /** Start drawing a curve (switch to the curve tool). */
  onDrawCurve(): void;
  /** Finish the curve being drawn (Enter). */
  onFinishCurve(): void;
  onError(message: string): void;
}

const LABEL_2D: Record<string, string> = { spin: 'spin', stretch: 'stretch', shear: 'shear' };

export class GeneratorPanel {
  private pane: Pane | null = null;
  private readonly paneRoot = document.createElement('div');
  private readonly message: HTMLElement;
  private form: GeneratorForm;
  private editing: string | null = null;
  private dim: 2 | 3;
  private syncing = false;
  private queued = false;
  private readonly stops: (() => void)[] = [];

  constructor(
    root: HTMLElement,
    private readonly doc: EditorDocument,
    private readonly history: History,
    private readonly options: GeneratorPanelOptions,
  ) {
    root.setAttribute('aria-label', 'generators');
    root.appendChild(this.paneRoot);
    this.message = note(root, 'generator-note');
    this.dim = doc.scene.dim;
    this.form = defaultForm(this.dim);
    this.stops.push(
      doc.events.on('changed', () => this.update()),
      doc.events.on('selectionChanged', () => this.update()),
    );
    this.build();
  }

  dispose(): void {
    for (const stop of this.stops) stop();
    this.pane?.dispose();
  }

  /** Add a curve through `points` from the current form (the end of drawing). */
  addCurve(points: readonly (readonly number[])[]): void {
    if (points.length < 2) {
      this.options.onError(
        'a curve needs at least 2 control points: click them with the curve tool (C), then press ' +
          'Enter',
      );
      return;
    }
    const type = this.form.type;
    this.form.type = 'curve';
    this.add({ controlPoints: points });
    this.form.type = type;
  }

  private update(): void {
    const dimChanged = this.doc.scene.dim !== this.dim;
    const selected =
      this.doc.selection.elements.length === 1 ? this.doc.selection.elements[0] : null;
    const key = selected && this.doc.state.elementKeys.includes(selected) ? selected : null;
    if (dimChanged) {
      this.dim = this.doc.scene.dim;
      this.form = defaultForm(this.dim);
    }
    if (key !== this.editing || dimChanged) {
      const wasEditing = this.editing !== null;
      this.editing = key;
      if (key) this.form = formFromElement(this.doc.element(key), this.dim);
      else if (wasEditing) this.form = { ...defaultForm(this.dim), type: this.form.type };
      this.rebuildSoon();
      return;
    }
    if (key) {
      // copy in place: the panel's bindings hold the nested objects
      const { center, axis, velocity, weights, ...flat } = formFromElement(
        this.doc.element(key),
        this.dim,
      );
      Object.assign(this.form.center, center);
      Object.assign(this.form.axis, axis);
      Object.assign(this.form.velocity, velocity);
      Object.assign(this.form.weights, weights);
      Object.assign(this.form, flat);
      this.syncing = true;
      this.pane?.refresh();
      this.syncing = false;
    }
  }

  private rebuildSoon(): void {
    if (this.queued) return;
    this.queued = true;
    queueMicrotask(() => {
      this.queued = false;
      this.build();
    });
  }

  private box() {
    return this.doc.scene.bounds;
  }

  private add(geometry: { controlPoints?: readonly (readonly number[])[] } = {}): void {
    const taken = new Set(this.doc.scene.elements.map((e) => e.id));
    const id = uniqueElementId(this.form.type, taken);
    try {
      const element = elementFromForm(this.form, this.dim, id, { ...geometry, box: this.box() });
      const command = new AddElementCommand(this.doc, element);
      this.history.execute(command);
      this.doc.select({ elements: [command.key] });
      this.message.textContent = `Added ${this.form.type} "${id}".`;
    } catch (error) {
      this.options.onError((error as Error).message);
    }
  }

  /** An edit of the form while an element is selected: set what changed, one command per key. */
  private edited(last: boolean): void {
    if (!this.editing) return;
    const key = this.editing;
    const before = this.doc.element(key);
    let after: Element;
    try {
      const controlPoints = before.type === 'curve' ? before.controlPoints : undefined;
      const box = 'min' in before ? { min: before.min, max: before.max } : this.box();
      after = elementFromForm({ ...this.form, type: before.type }, this.dim, before.id, {
        controlPoints,
        box,
      });
    } catch (error) {
      this.options.onError((error as Error).message);
      return;
    }
    try {
      const execute = () => {
        for (const k of changedKeys(before, after)) {
          this.history.execute(
            new SetElementPropertyCommand(
              this.doc,
              key,
              [k],
              (after as unknown as Record<string, unknown>)[k],
            ),
          );
        }
      };
      runEdit(this.doc, this.history, execute, last);
      this.message.textContent = '';
    } catch (error) {
      this.options.onError((error as Error).message);
      this.update();
    }
  }

  private build(): void {
    this.pane?.dispose();
    const f = this.form;
    const editing = this.editing ? this.doc.element(this.editing) : null;
    const pane = new Pane({
      container: this.paneRoot,
      title: editing ? `Generator "${editing.id}" (${editing.type})` : 'New generator',
    });
    this.pane = pane;
    const sync = () => this.syncing;
    const changed = (_v: unknown, last: boolean) => this.edited(last);
    const types = GENERATOR_TYPES.filter((t) => this.dim === 3 || t !== 'helix');
    if (!editing) {
      bind(
        pane,
        f,
        'type',
        { label: 'generator', options: Object.fromEntries(types.map((t) => [t, t])) },
        () => this.rebuildSoon(),
        sync,
      );
    }
    const type: GeneratorType = editing ? editing.type : f.type;
    const along = type === 'curve' || type === 'circle' || type === 'helix';
    bind(
      pane,
      f,
      'order',
      { label: 'order', options: { '0-jet': 0, '1-jet': 1 } },
      (_v, last) => {
        this.edited(last);
        this.rebuildSoon();
      },
      sync,
    );
    const shape = pane.addFolder({ title: 'Shape' });
    this.shapeFields(shape, type, changed);
    if (along) {
      const sampling = pane.addFolder({ title: 'Sampling' });
      bind(
        sampling,
        f,
        'sampling',
        { label: 'by', options: { count: 'count', spacing: 'spacing' } },
        changed,
        sync,
      );
      bind(sampling, f, 'count', { label: 'count', min: 1, max: 200, step: 1 }, changed, sync);
      bind(sampling, f, 'spacing', { label: 'spacing', min: 0.05, step: 0.05 }, changed, sync);
    } else {
      bind(
        shape,
        f,
        'spacing',
        { label: type === 'grid' ? 'spacing' : 'min distance', min: 0.05, step: 0.05 },
        changed,
        sync,
      );
    }
    const sigma = pane.addFolder({ title: 'Sigma' });
    if (along)
      bind(
        sigma,
        f,
        'sigmaProfile',
        {
          label: 'start → end',
          tooltip: 'Sigma grows (or shrinks) linearly from start to end along the generator',
        },
        changed,
        sync,
      );
    bind(
      sigma,
      f,
      'sigmaStart',
      { label: along ? 'sigma start' : 'sigma', min: 0.05, max: 3, step: 0.01 },
      changed,
      sync,
    );
    if (along)
      bind(
        sigma,
        f,
        'sigmaEnd',
        { label: 'sigma end', min: 0.05, max: 3, step: 0.01 },
        changed,
        sync,
      );
    if (along) {
      bind(pane, f, 'speed', { label: 'speed', step: 0.05 }, changed, sync);
      bind(
        pane,
        f,
        'frame',
        {
          label: 'frame',
          options: { Frenet: 'frenet', Bishop: 'bishop' },
          tooltip:
            'Local frame of the gradient template: Frenet follows the curvature, Bishop twists ' +
              'least (show frames in the scene panel)',
        },
        changed,
        sync,
      );
    } else {
      const v = pane.addFolder({ title: 'Velocity' });
      bind(v, f.velocity, 'x', { label: 'velocity x', step: 0.05 }, changed, sync);
      bind(v, f.velocity, 'y', { label: 'velocity y', step: 0.05 }, changed, sync);
      if (this.dim === 3)
        bind(v, f.velocity, 'z', { label: 'velocity z', step: 0.05 }, changed, sync);
    }
    if (f.order === 1) {
      const g = pane.addFolder({ title: 'Gradient template (local frame)' });
      bind(
        g,
        f,
        'gradientMode',
        {
          label: 'gradient mode',
          options: { 'relative (local frame)': 'relative', absolute: 'absolute' },
          tooltip:
            "Relative: the template is rotated into each particle's frame (T, N, B); absolute: " +
              "world axes",
        },
        changed,
        sync,
      );
      if (this.dim === 2) {
        for (const name of Object.keys(LABEL_2D))
          bind(g, f.weights, name as never, { label: `weight ${name}`, step: 0.05 }, changed, sync);
      } else {
        for (const row of TABLE_3D)
          bind(
            g,
            f.weights,
            row.name as never,
            { label: `weight ${row.name}`, step: 0.05 },
            changed,
            sync,
          );
      }
    }
    if (!editing) {
      if (type === 'curve') {
        pane
          .addButton({ title: 'Draw curve (C)', label: 'curve' })
          .on('click', () => this.options.onDrawCurve());
        pane
          .addButton({ title: 'Finish curve (Enter)', label: 'curve' })
          .on('click', () => this.options.onFinishCurve());
      } else {
        pane.addButton({ title: `Add ${type}`, label: 'add' }).on('click', () => this.add());
      }
    }
  }

  private shapeFields(
    shape: Container,
    type: GeneratorType,
    changed: (v: unknown, last: boolean) => void,
  ): void {
    const f = this.form;
    const sync = () => this.syncing;
    const three = this.dim === 3;
    if (type === 'curve') {
      bind(shape, f, 'closed', { label: 'closed' }, changed, sync);
      bind(
        shape,
        f,
        'spline',
        {
          label: 'spline',
          options: { 'Catmull-Rom': 'catmull-rom', 'B-spline': 'bspline', polyline: 'polyline' },
        },
        changed,
        sync,
      );
      return;
    }
    if (type === 'circle' || type === 'helix') {
      bind(shape, f.center, 'x', { label: 'center x', step: 0.1 }, changed, sync);
      bind(shape, f.center, 'y', { label: 'center y', step: 0.1 }, changed, sync);
      if (three) bind(shape, f.center, 'z', { label: 'center z', step: 0.1 }, changed, sync);
      bind(shape, f, 'radius', { label: 'radius', min: 0.05, step: 0.05 }, changed, sync);
      if (three) {
        const name = type === 'circle' ? 'normal' : 'axis';
        bind(shape, f.axis, 'x', { label: `${name} x`, step: 0.1 }, changed, sync);
        bind(shape, f.axis, 'y', { label: `${name} y`, step: 0.1 }, changed, sync);
        bind(shape, f.axis, 'z', { label: `${name} z`, step: 0.1 }, changed, sync);
      }
      if (type === 'helix') {
        bind(shape, f, 'pitch', { label: 'pitch', step: 0.1 }, changed, sync);
        bind(shape, f, 'turns', { label: 'turns', min: 0.1, step: 0.1 }, changed, sync);
      }
      return;
    }
    if (type === 'poisson') bind(shape, f, 'seed', { label: 'seed', step: 1 }, changed, sync);
  }
}
