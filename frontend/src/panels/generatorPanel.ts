/**
 * Generators (Tweakpane): curve (drawn by clicking control points), circle, helix, grid, Poisson
 * fill, with sampling, sigma (constant or start → end), speed, frame, order and the gradient
 * template in the local frame. A new curve, circle or helix is sampled by a spacing that follows
 * its sigma (generatorForm.ts defaultSpacing), and particles too far apart are warned about.
 * With no element selected the form describes the next one ("Add"); with one selected, every
 * edit applies to it as one undoable command.
 */
import { Pane } from 'tweakpane';
import { bakeElement } from '../interaction/bakeElement';
import type { EditorDocument, Element, Particle } from '../model/document';
import { AddElementCommand } from '../model/commands/addElement';
import { SetElementPropertyCommand } from '../model/commands/setElementProperty';
import { uniqueElementId } from '../model/commands/duplicate';
import { TABLE_3D } from '../model/gradients';
import type { History } from '../model/history';
import {
  changedKeys,
  defaultForm,
  defaultSpacing,
  gapWarning,
  elementFromForm,
  formFromElement,
  GENERATOR_TYPES,
  type GeneratorForm,
  type GeneratorType,
} from './generatorForm';
import { bind, bindNumber, type Container, type NumberField, note, runEdit } from './paneTools';
import { type NumberRule, positionRange, sigmaRange, type SliderRange } from './typedNumber';

const POSITIVE: NumberRule = { positive: true };
const COUNT: NumberRule = { integer: true, atLeast: 1 };

export interface GeneratorPanelOptions {
  /** Start drawing a curve (switch to the curve tool). */
  onDrawCurve(): void;
  /** Finish the curve being drawn (Enter). */
  onFinishCurve(): void;
  onError(message: string): void;
  /** The solved particles of an element ("Bake into particles"; none until solved). */
  solvedOf?(elementKey: string): Particle[];
}

const LABEL_2D: Record<string, string> = {
  spin: 'spin',
  stretch: 'stretch',
  shear: 'shear',
};

export class GeneratorPanel {
  private pane: Pane | null = null;
  private readonly paneRoot = document.createElement('div');
  private readonly message: HTMLElement;
  /** The sampling's gap warning (particles too far apart for their sigma), or empty. */
  private readonly gapNote: HTMLElement;
  private form: GeneratorForm;
  private editing: string | null = null;
  private dim: 2 | 3;
  private syncing = false;
  private queued = false;
  private readonly stops: (() => void)[] = [];
  private fields: NumberField[] = [];

  constructor(
    root: HTMLElement,
    private readonly doc: EditorDocument,
    private readonly history: History,
    private readonly options: GeneratorPanelOptions,
  ) {
    root.setAttribute('aria-label', 'generators');
    root.appendChild(this.paneRoot);
    this.message = note(root, 'generator-note');
    this.gapNote = note(root, 'generator-gap-warning');
    this.gapNote.setAttribute('role', 'status');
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
    // the sliders follow the scene box (and hold the values the form has now)
    for (const field of this.fields) field.fit();
    this.showGap();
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

  /** The gap warning for the form (and the selected curve's control points). */
  private showGap(): void {
    const element = this.editing ? this.doc.element(this.editing) : null;
    const points = element?.type === 'curve' ? element.controlPoints : [];
    const text = gapWarning(this.form, this.dim, points) ?? '';
    if (this.gapNote.textContent !== text) this.gapNote.textContent = text;
  }

  /** A new generator's spacing follows its sigma until the user sets the spacing. */
  private sigmaEdited(last: boolean): void {
    const f = this.form;
    if (!this.editing && f.spacingFollowsSigma) {
      f.spacing = defaultSpacing(f);
      for (const field of this.fields) field.fit();
      this.syncing = true;
      this.pane?.refresh();
      this.syncing = false;
    }
    this.edited(last);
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
      const element = elementFromForm(this.form, this.dim, id, {
        ...geometry,
        box: this.box(),
      });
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
    this.showGap();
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

  /** A number field of the form; `range` gives it a slider that follows the scene. */
  private number(
    parent: Container,
    obj: object,
    key: string,
    label: string,
    options: {
      rule?: NumberRule;
      range?: () => SliderRange;
      keyScale?: number;
      /** Instead of a plain edit (sigma: the spacing may follow). */
      onEdit?: (last: boolean) => void;
    } = {},
  ): void {
    const { onEdit, ...params } = options;
    const changed = (_v: number, last: boolean) => (onEdit ?? ((l) => this.edited(l)))(last);
    this.fields.push(
      bindNumber(parent, obj, key as never, { label, ...params }, changed, () => this.syncing),
    );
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
    this.fields = [];
    const sync = () => this.syncing;
    const sigmaSlider = () => sigmaRange(this.box());
    const changed = (_v: unknown, last: boolean) => this.edited(last);
    const types = GENERATOR_TYPES.filter((t) => this.dim === 3 || t !== 'helix');
    if (!editing) {
      bind(
        pane,
        f,
        'type',
        {
          label: 'generator',
          options: Object.fromEntries(types.map((t) => [t, t])),
        },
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
      this.number(sampling, f, 'count', 'count', {
        rule: COUNT,
        range: () => ({ min: 1, max: 200 }),
        keyScale: 1,
      });
      this.number(sampling, f, 'spacing', 'spacing', {
        rule: POSITIVE,
        onEdit: (last) => {
          f.spacingFollowsSigma = false; // set by the user: sigma no longer moves it
          this.edited(last);
        },
      });
    } else {
      this.number(shape, f, 'spacing', type === 'grid' ? 'spacing' : 'min distance', {
        rule: POSITIVE,
      });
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
    const sigmaField = {
      rule: POSITIVE,
      range: sigmaSlider,
      onEdit: (last: boolean) => this.sigmaEdited(last),
    };
    this.number(sigma, f, 'sigmaStart', along ? 'sigma start' : 'sigma', sigmaField);
    if (along) this.number(sigma, f, 'sigmaEnd', 'sigma end', sigmaField);
    if (along) {
      this.number(pane, f, 'speed', 'speed');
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
      for (const axis of this.dim === 3 ? ['x', 'y', 'z'] : ['x', 'y'])
        this.number(v, f.velocity, axis, `velocity ${axis}`);
    }
    if (f.order === 1) {
      const g = pane.addFolder({ title: 'Gradient template (local frame)' });
      bind(
        g,
        f,
        'gradientMode',
        {
          label: 'gradient mode',
          options: {
            'relative (local frame)': 'relative',
            absolute: 'absolute',
          },
          tooltip:
            "Relative: the template is rotated into each particle's frame (T, N, B); absolute: " +
            'world axes',
        },
        changed,
        sync,
      );
      if (this.dim === 2) {
        for (const name of Object.keys(LABEL_2D)) this.number(g, f.weights, name, `weight ${name}`);
      } else {
        for (const row of TABLE_3D) this.number(g, f.weights, row.name, `weight ${row.name}`);
      }
    }
    this.showGap();
    const solvedOf = this.options.solvedOf;
    if (editing && solvedOf) {
      const key = this.editing!;
      const bake = pane.addButton({ title: 'Bake into particles', label: 'bake' });
      bake.element.title =
        `Replace "${editing.id}" by its solved particles (free, same field) as one undo step`;
      bake.on('click', () => {
        try {
          const keys = bakeElement(this.doc, this.history, key, solvedOf(key));
          this.message.textContent = `Baked "${editing.id}" into ${keys.length} particles.`;
        } catch (error) {
          this.options.onError((error as Error).message);
        }
      });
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
          options: {
            'Catmull-Rom': 'catmull-rom',
            'B-spline': 'bspline',
            polyline: 'polyline',
          },
        },
        changed,
        sync,
      );
      return;
    }
    if (type === 'circle' || type === 'helix') {
      const axes = three ? ['x', 'y', 'z'] : ['x', 'y'];
      axes.forEach((axis, i) =>
        this.number(shape, f.center, axis, `center ${axis}`, {
          range: () => positionRange(this.box(), i),
        }),
      );
      this.number(shape, f, 'radius', 'radius', { rule: POSITIVE });
      if (three) {
        const name = type === 'circle' ? 'normal' : 'axis';
        for (const axis of axes)
          this.number(shape, f.axis, axis, `${name} ${axis}`, {
            keyScale: 0.1,
          });
      }
      if (type === 'helix') {
        this.number(shape, f, 'pitch', 'pitch', { keyScale: 0.1 });
        this.number(shape, f, 'turns', 'turns', {
          rule: POSITIVE,
          keyScale: 0.1,
        });
      }
      return;
    }
    if (type === 'poisson')
      this.number(shape, f, 'seed', 'seed', {
        rule: { integer: true },
        keyScale: 1,
      });
  }
}
