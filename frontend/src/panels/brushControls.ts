/**
 * The brush's options in the Motion panel: b (the pull of the brushed particle's momentum toward
 * the stroke's velocity), sigma, the particle (a 0-jet, or a 1-jet with a gradient template and
 * its strength, model/brushJet.ts) and the scatter (N particles within a radius of the stroke's
 * start, from a seed, model/brushScatter.ts). `read` gives them as the brush's model takes them.
 */
import {
  BRUSH_TEMPLATE_LABELS,
  BRUSH_TEMPLATES,
  type BrushParticle,
  type BrushTemplate,
} from '../model/brushJet';
import { MAX_SCATTER, type ScatterOptions } from '../model/brushScatter';
import { h, labelled } from '../view/dom';

export interface BrushSettings {
  readonly blend: number;
  readonly sigma: number;
  readonly particle: BrushParticle;
  readonly scatter: ScatterOptions;
}

const number = (doc: Document, name: string, value: number, attrs: Record<string, string>) =>
  h(doc, 'input', { type: 'number', name, value, step: 'any', 'data-testid': name, ...attrs });

export class BrushControls {
  /** The rows to show under the brush's button. */
  readonly rows: HTMLElement[];
  private readonly blend: HTMLInputElement;
  private readonly sigma: HTMLInputElement;
  private readonly particle: HTMLSelectElement;
  private readonly template: HTMLSelectElement;
  private readonly strength: HTMLInputElement;
  private readonly count: HTMLInputElement;
  private readonly radius: HTMLInputElement;
  private readonly seed: HTMLInputElement;

  constructor(doc: Document, lead: HTMLElement) {
    this.blend = number(doc, 'brush-blend', 0.5, { min: '0', max: '1', 'aria-label': 'b' });
    this.sigma = number(doc, 'brush-sigma', 0.5, { min: '0', 'aria-label': 'Brush sigma' });
    this.particle = h(
      doc, 'select', { name: 'brush-particle', 'data-testid': 'brush-particle',
        'aria-label': 'Brushed particle' },
      h(doc, 'option', { value: '0-jet' }, '0-jet'),
      h(doc, 'option', { value: '1-jet' }, '1-jet'),
    );  // prettier-ignore
    this.template = h(
      doc, 'select', { name: 'brush-template', 'data-testid': 'brush-template',
        'aria-label': 'Gradient template', title: 'The 1-jet\'s velocity gradient, turned with ' +
        'the stroke: the particle carries the mu that gives it' },
      ...BRUSH_TEMPLATES.map((t) => h(doc, 'option', { value: t }, BRUSH_TEMPLATE_LABELS[t])),
    );  // prettier-ignore
    this.strength = number(doc, 'brush-strength', 1, {
      'aria-label': 'Template strength', title: 'The gradient\'s rate (1 / time)',
    });  // prettier-ignore
    this.count = number(doc, 'brush-scatter', 0, {
      min: '0', max: String(MAX_SCATTER), step: '1', 'aria-label': 'Scatter N',
      title: 'Free particles scattered around the stroke\'s start (0: none)',
    });  // prettier-ignore
    this.radius = number(doc, 'brush-radius', 0.5, { min: '0', 'aria-label': 'Brush radius' });
    this.seed = number(doc, 'brush-seed', 1, { step: '1', 'aria-label': 'Scatter seed' });
    this.particle.addEventListener('change', () => this.showParticle());
    this.rows = [
      h(doc, 'div', { class: 'jf-row' }, lead, labelled(doc, 'b ', this.blend),
        labelled(doc, 'sigma ', this.sigma)),
      h(doc, 'div', { class: 'jf-row' }, labelled(doc, 'Particle ', this.particle),
        this.template, labelled(doc, 'strength ', this.strength)),
      h(doc, 'div', { class: 'jf-row' }, labelled(doc, 'Scatter N ', this.count),
        labelled(doc, 'radius ', this.radius), labelled(doc, 'seed ', this.seed)),
    ];  // prettier-ignore
    this.showParticle();
  }

  /** The options as set; a field that is not a number is named. */
  read(): BrushSettings {
    const value = (input: HTMLInputElement, name: string) => {
      const x = Number(input.value);
      if (input.value.trim() === '' || !Number.isFinite(x))
        throw new RangeError(`${name} must be a number, got ${JSON.stringify(input.value)}`);
      return x;
    };
    const particle: BrushParticle =
      this.particle.value === '1-jet'
        ? { kind: '1-jet', template: this.template.value as BrushTemplate,
            strength: value(this.strength, 'strength') }
        : { kind: '0-jet' };  // prettier-ignore
    return {
      blend: value(this.blend, 'b'),
      sigma: value(this.sigma, 'sigma'),
      particle,
      scatter: {
        count: value(this.count, 'Scatter N'),
        radius: value(this.radius, 'radius'),
        seed: value(this.seed, 'seed'),
      },
    };
  }

  /** The template and its strength mean something for a 1-jet only. */
  private showParticle(): void {
    const off = this.particle.value !== '1-jet';
    this.template.disabled = off;
    this.strength.disabled = off;
  }
}
