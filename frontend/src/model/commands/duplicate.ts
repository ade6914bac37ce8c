import type { DocState, EditorDocument, Element, Particle } from '../document';
import { checkVector, type Vec } from '../particles';
import { DocCommand, indexOfKey } from './docCommand';
import { structuredClone } from '../host';

export type DuplicateJSON = {
  type: 'duplicate';
  particles: string[];
  elements: string[];
  offset: Vec;
  newParticleKeys: string[];
  newElementKeys: string[];
  newElementIds: string[];
};

/** Shift every point of an element by `offset` (control points, centre, box corners). */
function shiftElement(element: Element, offset: readonly number[]): Element {
  const add = (p: readonly number[]) => p.map((x, i) => x + offset[i]);
  const out = structuredClone(element) as unknown as Record<
    string,
    number[] | number[][] | unknown
  >;
  if (Array.isArray(out.controlPoints))
    out.controlPoints = (out.controlPoints as number[][]).map(add);
  for (const key of ['center', 'min', 'max'])
    if (Array.isArray(out[key])) out[key] = add(out[key] as number[]);
  return out as unknown as Element;
}

/** An element id like `base`, `base-2`, ... not in `taken`. */
export function uniqueElementId(base: string, taken: ReadonlySet<string>): string {
  const stem = base.replace(/-\d+$/, '');
  for (let n = 2; ; n += 1) {
    const id = `${stem}-${n}`;
    if (!taken.has(id)) return id;
  }
}

/**
 * Copy the given particles and elements, shifted by `offset`, appended at the end. Copies of
 * elements get new unique ids; copied particles drop `id` and `element` (they are hand-placed).
 * Keys and ids are chosen at construction so a JSON replay produces the same document.
 */
export class DuplicateCommand extends DocCommand {
  static readonly TYPE = 'duplicate';
  readonly type = DuplicateCommand.TYPE;
  readonly particles: readonly string[];
  readonly elements: readonly string[];
  readonly offset: Vec;
  readonly newParticleKeys: readonly string[];
  readonly newElementKeys: readonly string[];
  readonly newElementIds: readonly string[];

  constructor(
    doc: EditorDocument,
    selection: { particles?: readonly string[]; elements?: readonly string[] },
    offset: readonly number[],
    fixed?: {
      newParticleKeys: readonly string[];
      newElementKeys: readonly string[];
      newElementIds: readonly string[];
    },
  ) {
    super(doc);
    this.particles = [...(selection.particles ?? [])];
    this.elements = [...(selection.elements ?? [])];
    if (this.particles.length + this.elements.length === 0)
      throw new RangeError('duplicate needs at least one particle or element');
    this.offset = checkVector('offset', offset, doc.scene.dim);
    if (fixed) {
      this.newParticleKeys = [...fixed.newParticleKeys];
      this.newElementKeys = [...fixed.newElementKeys];
      this.newElementIds = [...fixed.newElementIds];
      [...this.newParticleKeys, ...this.newElementKeys].forEach((k) => doc.reserveKey(k));
    } else {
      this.newParticleKeys = this.particles.map(() => doc.newKey('p'));
      this.newElementKeys = this.elements.map(() => doc.newKey('e'));
      const taken = new Set(doc.scene.elements.map((e) => e.id));
      this.newElementIds = this.elements.map((key) => {
        const id = uniqueElementId(doc.element(key).id, taken);
        taken.add(id);
        return id;
      });
    }
    if (
      this.newParticleKeys.length !== this.particles.length ||
      this.newElementKeys.length !== this.elements.length ||
      this.newElementIds.length !== this.elements.length
    ) {
      throw new RangeError('duplicate: one new key per copied item is needed');
    }
  }

  protected next(state: DocState): DocState {
    const add = (p: readonly number[]) => p.map((x, i) => x + this.offset[i]);
    const particles: Particle[] = this.particles.map((key) => {
      const {
        id: _id,
        element: _element,
        ...rest
      } = state.scene.particles[indexOfKey(state.particleKeys, key, 'particle')];
      return { ...structuredClone(rest), position: add(rest.position) as Particle['position'] };
    });
    const taken = new Set(state.scene.elements.map((e) => e.id));
    const elements: Element[] = this.elements.map((key, i) => {
      const id = this.newElementIds[i];
      if (taken.has(id)) throw new RangeError(`element id ${JSON.stringify(id)} is already in use`);
      const source = state.scene.elements[indexOfKey(state.elementKeys, key, 'element')];
      return { ...shiftElement(source, this.offset), id };
    });
    return {
      scene: {
        ...state.scene,
        particles: [...state.scene.particles, ...particles],
        elements: [...state.scene.elements, ...elements],
      },
      particleKeys: [...state.particleKeys, ...this.newParticleKeys],
      elementKeys: [...state.elementKeys, ...this.newElementKeys],
    };
  }

  toJSON(): DuplicateJSON {
    return {
      type: 'duplicate',
      particles: [...this.particles],
      elements: [...this.elements],
      offset: [...this.offset],
      newParticleKeys: [...this.newParticleKeys],
      newElementKeys: [...this.newElementKeys],
      newElementIds: [...this.newElementIds],
    };
  }

  static fromJSON(doc: EditorDocument, json: DuplicateJSON): DuplicateCommand {
    return new DuplicateCommand(
      doc,
      { particles: json.particles, elements: json.elements },
      json.offset,
      json,
    );
  }
}
