import type { DocState, EditorDocument } from '../document';
import type { Command } from '../history';
import { DocCommand } from './docCommand';

export type SetKernelAJSON = {
  type: 'setKernelA';
  a: number;
};

function checkA(a: number): number {
  if (!(Number.isFinite(a) && a >= 0 && a <= 1))
    throw new RangeError(`kernel a must be in [0, 1], got ${a}`);
  return a;
}

/** Set the kernel blend a (1 divergence-free, 0 plain Gaussian); slider drags merge. */
export class SetKernelACommand extends DocCommand {
  static readonly TYPE = 'setKernelA';
  readonly type = SetKernelACommand.TYPE;
  readonly mergeKey = SetKernelACommand.TYPE;
  private value: number;

  constructor(doc: EditorDocument, a: number) {
    super(doc);
    this.value = checkA(a);
  }

  get a(): number {
    return this.value;
  }

  absorb(next: Command): void {
    if (!(next instanceof SetKernelACommand))
      throw new RangeError(`${this.type}: cannot absorb ${next.type}`);
    this.value = next.value;
  }

  protected next(state: DocState): DocState {
    return {
      ...state,
      scene: { ...state.scene, kernel: { ...state.scene.kernel, a: this.value } },
    };
  }

  toJSON(): SetKernelAJSON {
    return { type: 'setKernelA', a: this.value };
  }

  static fromJSON(doc: EditorDocument, json: SetKernelAJSON): SetKernelACommand {
    return new SetKernelACommand(doc, json.a);
  }
}
