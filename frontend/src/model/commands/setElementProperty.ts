import type { DocState, EditorDocument, Element } from '../document';
import type { Command } from '../history';
import { getIn, type KeyPath, setIn } from '../keyPath';
import { DocCommand, indexOfKey, withElementAt } from './docCommand';
import { checkElementValid } from './elementChecks';
import { structuredClone } from '../host';

export type SetElementPropertyJSON = {
  type: 'setElementProperty';
  key: string;
  path: (string | number)[];
  value: unknown;
};

/**
 * Set the value at a key path inside one element (`['radius']`, `['sigma', 'start']`,
 * `['controlPoints', 2, 0]`, `['gradient', 'terms']`); `undefined` removes an object key. The
 * element must stay valid (schema and semantic checks). Setting `order` to 0 also removes
 * `gradient` (only order 1 has one); renaming `id` renames the `element` reference of its
 * particles. `type` cannot be set (replace the element instead). Consecutive edits of the same path
 * merge (slider drags).
 */
export class SetElementPropertyCommand extends DocCommand {
  static readonly TYPE = 'setElementProperty';
  readonly type = SetElementPropertyCommand.TYPE;
  readonly key: string;
  readonly path: KeyPath;
  private valueNow: unknown;

  constructor(doc: EditorDocument, key: string, path: KeyPath, value: unknown) {
    super(doc);
    if (!Array.isArray(path) || path.length === 0)
      throw new RangeError(`path must be a non-empty key path, got ${JSON.stringify(path)}`);
    if (path[0] === 'type')
      throw new RangeError('path: the element type cannot be changed, replace the element');
    this.key = key;
    this.path = [...path];
    this.valueNow = value === undefined ? undefined : structuredClone(value);
    this.next(doc.state); // validate now
  }

  get value(): unknown {
    return this.valueNow;
  }

  get mergeKey(): string {
    return `${this.type}:${this.key}:${JSON.stringify(this.path)}`;
  }

  absorb(next: Command): void {
    if (!(next instanceof SetElementPropertyCommand) || next.mergeKey !== this.mergeKey) {
      throw new RangeError(`${this.type}: cannot absorb ${next.type}`);
    }
    this.valueNow = next.valueNow;
  }

  protected next(state: DocState): DocState {
    const index = indexOfKey(state.elementKeys, this.key, 'element');
    const old = state.scene.elements[index];
    let element = setIn(
      old,
      this.path,
      this.valueNow === undefined ? undefined : structuredClone(this.valueNow),
    ) as Element;
    if (this.path.length === 1 && this.path[0] === 'order' && this.valueNow === 0) {
      element = setIn(element, ['gradient'], undefined);
    }
    let next = withElementAt(state, index, element);
    if (this.path[0] === 'id' && element.id !== old.id) {
      if (state.scene.elements.some((e, i) => i !== index && e.id === element.id)) {
        throw new RangeError(`element id ${JSON.stringify(element.id)} is already in use`);
      }
      const particles = next.scene.particles.map((p) =>
        p.element === old.id ? { ...p, element: element.id } : p,
      );
      next = { ...next, scene: { ...next.scene, particles } };
    }
    checkElementValid(next.scene, index);
    return next;
  }

  /** The current value at the path (what an inspector shows). */
  static read(doc: EditorDocument, key: string, path: KeyPath): unknown {
    return getIn(doc.element(key), path);
  }

  toJSON(): SetElementPropertyJSON {
    return {
      type: 'setElementProperty',
      key: this.key,
      path: [...this.path],
      value: this.valueNow,
    };
  }

  static fromJSON(doc: EditorDocument, json: SetElementPropertyJSON): SetElementPropertyCommand {
    return new SetElementPropertyCommand(doc, json.key, json.path, json.value);
  }
}
