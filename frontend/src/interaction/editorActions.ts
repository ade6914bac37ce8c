/** What each keyboard / toolbar action does to the document, the history and the tools. */
import { DuplicateCommand } from '../model/commands/duplicate';
import { RemoveElementsCommand } from '../model/commands/removeElements';
import { RemoveParticlesCommand } from '../model/commands/removeParticles';
import type { EditorDocument } from '../model/document';
import type { History } from '../model/history';
import type { EditorController } from './editorController';
import type { EditorAction } from './shortcuts';

export interface ActionContext {
  readonly doc: EditorDocument;
  readonly history: History;
  readonly controller: EditorController;
  readonly help: { readonly visible: boolean; toggle(): void; hide(): void };
  /** Add the drawn curve and leave the curve tool. */
  finishCurve(): void;
  /** Grid snapping (G toggles it). */
  readonly snap?: { toggle(): void };
}

/** Offset of duplicates: 5 % of the box to the right and down. */
export function duplicateOffset(bounds: {
  min: readonly number[];
  max: readonly number[];
}): number[] {
  return bounds.min.map((lo, i) =>
    i === 0 ? 0.05 * (bounds.max[i] - lo) : i === 1 ? -0.05 * (bounds.max[i] - lo) : 0,
  );
}

export function runEditorAction(action: EditorAction, ctx: ActionContext): void {
  const { doc, history, controller, help } = ctx;
  const { particles, elements } = doc.selection;
  switch (action) {
    case 'tool-select':
      return controller.setTool('select');
    case 'tool-add':
      return controller.setTool('add');
    case 'tool-curve':
      return controller.setTool('curve');
    case 'tool-smoke':
      return controller.setTool('smoke');
    case 'undo':
      history.undo();
      return;
    case 'redo':
      history.redo();
      return;
    case 'help':
      return help.toggle();
    case 'toggle-snap':
      ctx.snap?.toggle();
      return;
    case 'finish-curve':
      if (controller.tool === 'curve') ctx.finishCurve();
      return;
    case 'cancel':
      if (help.visible) help.hide();
      else controller.cancel();
      return;
    case 'delete':
      if (particles.length) history.execute(new RemoveParticlesCommand(doc, particles));
      if (elements.length) history.execute(new RemoveElementsCommand(doc, elements));
      return;
    case 'duplicate': {
      if (particles.length + elements.length === 0) return;
      const command = new DuplicateCommand(
        doc,
        { particles, elements },
        duplicateOffset(doc.scene.bounds),
      );
      history.execute(command);
      doc.select({ particles: command.newParticleKeys, elements: command.newElementKeys });
      return;
    }
  }
}
