import type { DocState, EditorDocument, JetfieldScene } from '../document';
import { checkVector, type Vec } from '../particles';
import { DocCommand } from './docCommand';

export type SetBoundsJSON = {
  type: 'setBounds';
  min: Vec;
  max: Vec;
};

/** Set the scene's box of interest; min < max on every axis. */
export class SetBoundsCommand extends DocCommand {
  static readonly TYPE = 'setBounds';
  readonly type = SetBoundsCommand.TYPE;
  readonly min: Vec;
  readonly max: Vec;

  constructor(doc: EditorDocument, bounds: { min: readonly number[]; max: readonly number[] }) {
    super(doc);
    const dim = doc.scene.dim;
    this.min = checkVector('bounds.min', bounds.min, dim);
    this.max = checkVector('bounds.max', bounds.max, dim);
    this.min.forEach((lo, i) => {
      if (!(lo < this.max[i]))
        throw new RangeError(
          `bounds.min[${i}] must be < bounds.max[${i}], got ${lo} and ${this.max[i]}`,
        );
    });
  }

  protected next(state: DocState): DocState {
    const bounds = { min: [...this.min], max: [...this.max] } as JetfieldScene['bounds'];
    return { ...state, scene: { ...state.scene, bounds } };
  }

  toJSON(): SetBoundsJSON {
    return { type: 'setBounds', min: [...this.min], max: [...this.max] };
  }

  static fromJSON(doc: EditorDocument, json: SetBoundsJSON): SetBoundsCommand {
    return new SetBoundsCommand(doc, json);
  }
}
