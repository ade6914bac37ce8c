import type { DocState, Element, EditorDocument } from '../document';
import { DocCommand } from './docCommand';
import { checkElementValid } from './elementChecks';
import { structuredClone } from '../host';

export type AddElementJSON = {
  type: 'addElement';
  element: Element;
  key: string;
};

/** Append a generator element; it must be valid (schema and semantic checks) and its id unused. */
export class AddElementCommand extends DocCommand {
  static readonly TYPE = 'addElement';
  readonly type = AddElementCommand.TYPE;
  readonly element: Element;
  readonly key: string;

  constructor(doc: EditorDocument, element: Element, options: { key?: string } = {}) {
    super(doc);
    this.element = structuredClone(element);
    this.key = options.key ?? doc.newKey('e');
    doc.reserveKey(this.key);
    this.next(doc.state); // validate now
  }

  protected next(state: DocState): DocState {
    if (state.scene.elements.some((e) => e.id === this.element.id)) {
      throw new RangeError(`element id ${JSON.stringify(this.element.id)} is already in use`);
    }
    const scene = {
      ...state.scene,
      elements: [...state.scene.elements, structuredClone(this.element)],
    };
    checkElementValid(scene, scene.elements.length - 1);
    return { ...state, scene, elementKeys: [...state.elementKeys, this.key] };
  }

  toJSON(): AddElementJSON {
    return { type: 'addElement', element: structuredClone(this.element), key: this.key };
  }

  static fromJSON(doc: EditorDocument, json: AddElementJSON): AddElementCommand {
    return new AddElementCommand(doc, json.element, { key: json.key });
  }
}
