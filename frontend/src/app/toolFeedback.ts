/**
 * What the page shows of the pointer tools: the pressed tool button, the viewport's cursor
 * (data-tool on #viewport), their hints in the status line, the curve being drawn and the
 * box-select rectangle.
 */
import type { EditorController } from '../interaction/editorController';
import type { ScreenRect } from '../interaction/picking';
import type { StatusKind } from '../view/statusView';

/** The status line's hint while the curve tool is on. */
export const CURVE_HINT =
  'Curve: click control points in the box, then Enter (or Finish curve) adds the curve; ' +
  'Esc cancels.';

export interface ToolViews {
  readonly toolbar: { setTool(tool: EditorController['tool']): void };
  /** The viewport's root element (its data-tool picks the cursor, style.css). */
  readonly viewport: HTMLElement;
  readonly status: { show(kind: StatusKind, text: string): void };
  /** The box-select rectangle (view/selectionBox.ts). */
  readonly box: { show(rect: ScreenRect | null): void };
  /** Draws the scene again, with the curve being drawn (app/sceneDrawing.ts). */
  readonly drawing: { redraw(): void };
}

export function showToolFeedback(controller: EditorController, views: ToolViews): void {
  controller.events.on('tool', ({ tool }) => {
    views.toolbar.setTool(tool);
    views.viewport.dataset.tool = tool;
    if (tool === 'curve') views.status.show('idle', CURVE_HINT);
  });
  controller.events.on('draft', () => views.drawing.redraw());
  controller.events.on('hint', ({ message, warning }) =>
    views.status.show(warning ? 'warning' : 'idle', message),
  );
  controller.events.on('box', ({ rect }) => views.box.show(rect));
  views.toolbar.setTool(controller.tool);
}
