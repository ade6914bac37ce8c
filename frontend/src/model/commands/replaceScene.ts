import type { DocState, EditorDocument, JetfieldScene } from '../document';
import { checkScene } from '../sceneSemantics';
import { formatSceneErrors } from '../validateScene';
import { DocCommand } from './docCommand';
import { structuredClone } from '../host';

export type ReplaceSceneJSON = {
  type: 'replaceScene';
  scene: JetfieldScene;
  particleKeys: string[];
  elementKeys: string[];
  label: string;
};

/**
 * Replace the whole scene (new scene, load a preset or a file) as one undoable step. The scene must
 * pass the schema and the semantic checks; it gets fresh keys (fixed now, so a JSON replay produces
 * the same keys).
 */
export class ReplaceSceneCommand extends DocCommand {
  static readonly TYPE = 'replaceScene';
  readonly type = ReplaceSceneCommand.TYPE;
  readonly label: string;
  private readonly target: DocState;

  constructor(
    doc: EditorDocument,
    scene: unknown,
    options: {
      label?: string;
      particleKeys?: readonly string[];
      elementKeys?: readonly string[];
    } = {},
  ) {
    super(doc);
    const result = checkScene(scene);
    if (!result.ok) throw new RangeError(`scene is not valid: ${formatSceneErrors(result.errors)}`);
    const copy = structuredClone(result.scene);
    const keyed = doc.keyed(copy);
    this.target = {
      scene: copy,
      particleKeys: options.particleKeys ? [...options.particleKeys] : keyed.particleKeys,
      elementKeys: options.elementKeys ? [...options.elementKeys] : keyed.elementKeys,
    };
    [...this.target.particleKeys, ...this.target.elementKeys].forEach((k) => doc.reserveKey(k));
    this.label = options.label ?? 'replace scene';
  }

  get scene(): JetfieldScene {
    return this.target.scene;
  }

  protected next(): DocState {
    return this.target;
  }

  toJSON(): ReplaceSceneJSON {
    return {
      type: 'replaceScene',
      scene: structuredClone(this.target.scene),
      particleKeys: [...this.target.particleKeys],
      elementKeys: [...this.target.elementKeys],
      label: this.label,
    };
  }

  static fromJSON(doc: EditorDocument, json: ReplaceSceneJSON): ReplaceSceneCommand {
    return new ReplaceSceneCommand(doc, json.scene, json);
  }
}
