/**
 * The generated particle being inspected: a click on a particle an element made (as solved)
 * selects the element and picks that particle, which the inspector shows read-only (its values,
 * its element named) and the view draws in full. The pick follows each new solve (the same
 * element's particle at the same place) and ends when the selection moves elsewhere.
 */
import type { EditorDocument, Particle } from '../model/document';
import { Emitter } from '../model/emitter';

export interface PickedParticle {
  /** Index among the solved particles an element generated (the drawn generated particles). */
  readonly index: number;
  readonly particle: Particle;
  /** The element's key and id. */
  readonly elementKey: string;
  readonly elementId: string;
}

export interface GeneratedPickEvents {
  changed: { picked: PickedParticle | null };
}

const samePoint = (a: readonly number[], b: readonly number[]) =>
  a.length === b.length && a.every((x, i) => Math.abs(x - b[i]) <= 1e-9 * (1 + Math.abs(x)));

export class GeneratedPick {
  readonly events = new Emitter<GeneratedPickEvents>();
  private generated: Particle[] = [];
  private wanted: { elementKey: string; position: readonly number[] } | null = null;
  private current: PickedParticle | null = null;

  constructor(private readonly doc: EditorDocument) {
    // an element removed (or baked) takes its pick with it
    doc.events.on('changed', () => this.resolve());
    doc.events.on('selectionChanged', (selection) => {
      const key = this.wanted?.elementKey;
      const only = selection.particles.length === 0 && selection.elements.length === 1;
      if (key !== undefined && !(only && selection.elements[0] === key)) this.pick(null);
    });
  }

  get picked(): PickedParticle | null {
    return this.current;
  }

  /** The solved particles (all of them; those of elements are the generated ones). */
  setSolved(particles: readonly Particle[]): void {
    this.generated = particles.filter((p) => p.element !== undefined);
    this.resolve();
  }

  /** Pick the generated particle of element `elementKey` at `position`, or none. */
  pick(target: { elementKey: string; position: readonly number[] } | null): void {
    this.wanted = target;
    this.resolve();
  }

  /** The solved particles of the element `elementKey` (empty when not solved yet). */
  particlesOf(elementKey: string): Particle[] {
    if (!this.doc.state.elementKeys.includes(elementKey)) return [];
    const id = this.doc.element(elementKey).id;
    return this.generated.filter((p) => p.element === id);
  }

  private resolve(): void {
    const next = this.find();
    const same =
      next === this.current ||
      (next !== null &&
        this.current !== null &&
        next.index === this.current.index &&
        next.particle === this.current.particle);
    if (same) return;
    this.current = next;
    this.events.emit('changed', { picked: next });
  }

  private find(): PickedParticle | null {
    const wanted = this.wanted;
    if (!wanted || !this.doc.state.elementKeys.includes(wanted.elementKey)) return null;
    const elementId = this.doc.element(wanted.elementKey).id;
    const index = this.generated.findIndex(
      (p) => p.element === elementId && samePoint(p.position, wanted.position),
    );
    if (index < 0) return null;
    return { index, particle: this.generated[index], elementKey: wanted.elementKey, elementId };
  }
}
