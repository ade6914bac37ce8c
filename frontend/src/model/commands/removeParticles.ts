import type { DocState, EditorDocument } from '../document';
import { checkKeyList, DocCommand, indexOfKey } from './docCommand';

export type RemoveParticlesJSON = {
  type: 'removeParticles';
  keys: string[];
};

/**
 * Remove several particles at once (one undo step); undo puts each back at its index with its key.
 */
export class RemoveParticlesCommand extends DocCommand {
  static readonly TYPE = 'removeParticles';
  readonly type = RemoveParticlesCommand.TYPE;
  readonly keys: readonly string[];

  constructor(doc: EditorDocument, keys: readonly string[]) {
    super(doc);
    this.keys = checkKeyList(keys, 'keys');
  }

  protected next(state: DocState): DocState {
    const drop = new Set(this.keys.map((k) => indexOfKey(state.particleKeys, k, 'particle')));
    return {
      ...state,
      scene: { ...state.scene, particles: state.scene.particles.filter((_, i) => !drop.has(i)) },
      particleKeys: state.particleKeys.filter((_, i) => !drop.has(i)),
    };
  }

  toJSON(): RemoveParticlesJSON {
    return { type: 'removeParticles', keys: [...this.keys] };
  }

  static fromJSON(doc: EditorDocument, json: RemoveParticlesJSON): RemoveParticlesCommand {
    return new RemoveParticlesCommand(doc, json.keys);
  }
}
