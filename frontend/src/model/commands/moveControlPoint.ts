import type { DocState, EditorDocument } from '../document';
import { setIn } from '../keyPath';
import { checkVector, type Vec } from '../particles';
import { DocCommand, indexOfKey, withElementAt } from './docCommand';

export type MoveControlPointJSON = {
  type: 'moveControlPoint';
  key: string;
  index: number;
  from: Vec;
  to: Vec;
};

/** Move control point `index` of a curve element from `from` to `to` (a drag is one command). */
export class MoveControlPointCommand extends DocCommand {
  static readonly TYPE = 'moveControlPoint';
  readonly type = MoveControlPointCommand.TYPE;
  readonly key: string;
  readonly index: number;
  readonly from: Vec;
  readonly to: Vec;

  constructor(
    doc: EditorDocument,
    key: string,
    index: number,
    from: readonly number[],
    to: readonly number[],
  ) {
    super(doc);
    const element = doc.element(key);
    if (element.type !== 'curve')
      throw new RangeError(
        `element ${JSON.stringify(element.id)} is a ${element.type}, not a curve`,
      );
    if (!(Number.isInteger(index) && index >= 0 && index < element.controlPoints.length)) {
      throw new RangeError(`index must be in 0..${element.controlPoints.length - 1}, got ${index}`);
    }
    this.key = key;
    this.index = index;
    this.from = checkVector('from', from, doc.scene.dim);
    this.to = checkVector('to', to, doc.scene.dim);
  }

  protected next(state: DocState): DocState {
    return withControlPoint(state, this.key, this.index, this.to);
  }

  /** Restore the pointer-down position (the state before execute may have been a drag preview). */
  override undo(): void {
    this.doc.apply(withControlPoint(this.doc.state, this.key, this.index, this.from), this.type);
  }

  toJSON(): MoveControlPointJSON {
    return {
      type: 'moveControlPoint',
      key: this.key,
      index: this.index,
      from: [...this.from],
      to: [...this.to],
    };
  }

  static fromJSON(doc: EditorDocument, json: MoveControlPointJSON): MoveControlPointCommand {
    return new MoveControlPointCommand(doc, json.key, json.index, json.from, json.to);
  }
}

/**
 * The state with control point `index` of element `key` at `point` (also used by drag previews).
 */
export function withControlPoint(
  state: DocState,
  key: string,
  index: number,
  point: readonly number[],
): DocState {
  const at = indexOfKey(state.elementKeys, key, 'element');
  return withElementAt(
    state,
    at,
    setIn(state.scene.elements[at], ['controlPoints', index], [...point]),
  );
}
