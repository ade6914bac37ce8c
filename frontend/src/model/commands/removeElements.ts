import type { DocState, EditorDocument } from '../document';
import { checkKeyList, DocCommand, indexOfKey } from './docCommand';

export type RemoveElementsJSON = {
  type: 'removeElements';
  keys: string[];
};

/**
 * Remove elements, and with them the particles they generated (those whose `element` names
 * one of them), so no particle refers to a missing element. Undo restores both.
 */
export class RemoveElementsCommand extends DocCommand {
  static readonly TYPE = 'removeElements';
  readonly type = RemoveElementsCommand.TYPE;
  readonly keys: readonly string[];

  constructor(doc: EditorDocument, keys: readonly string[]) {
    super(doc);
    this.keys = checkKeyList(keys, 'keys');
    for (const key of this.keys) doc.elementIndex(key);
  }

  protected next(state: DocState): DocState {
    const drop = new Set(this.keys.map((k) => indexOfKey(state.elementKeys, k, 'element')));
    const ids = new Set(state.scene.elements.filter((_, i) => drop.has(i)).map((e) => e.id));
    const keepParticle = state.scene.particles.map(
      (p) => p.element === undefined || !ids.has(p.element),
    );
    return {
      scene: {
        ...state.scene,
        elements: state.scene.elements.filter((_, i) => !drop.has(i)),
        particles: state.scene.particles.filter((_, i) => keepParticle[i]),
      },
      elementKeys: state.elementKeys.filter((_, i) => !drop.has(i)),
      particleKeys: state.particleKeys.filter((_, i) => keepParticle[i]),
    };
  }

  toJSON(): RemoveElementsJSON {
    return { type: 'removeElements', keys: [...this.keys] };
  }

  static fromJSON(doc: EditorDocument, json: RemoveElementsJSON): RemoveElementsCommand {
    return new RemoveElementsCommand(doc, json.keys);
  }
}
