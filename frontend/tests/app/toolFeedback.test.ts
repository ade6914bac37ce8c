// @vitest-environment jsdom
import { describe, expect, it } from 'vitest';
import { CURVE_HINT, showToolFeedback } from '../../src/app/toolFeedback';
import { EditorController } from '../../src/interaction/editorController';
import type { ScreenRect } from '../../src/interaction/picking';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { History } from '../../src/model/history';
import { Toolbar } from '../../src/view/toolbar';

function setup() {
  const doc = new EditorDocument(emptyScene(2));
  const view = {
    dim: 2 as const,
    worldToClient: (p: readonly number[]): [number, number] => [p[0] * 10, p[1] * 10],
    clientToPlane: (x: number, y: number) => [x / 10, y / 10],
  };
  const controller = new EditorController(doc, new History(), view);
  const toolbarRoot = document.createElement('div');
  const noop = () => undefined;
  const toolbar = new Toolbar(toolbarRoot, { tool: noop, undo: noop, redo: noop, help: noop });
  const viewport = document.createElement('main');
  const lines: string[] = [];
  const boxes: (ScreenRect | null)[] = [];
  let redraws = 0;
  showToolFeedback(controller, {
    toolbar,
    viewport,
    status: { show: (kind, text) => lines.push(`${kind}: ${text}`) },
    box: { show: (rect) => boxes.push(rect) },
    drawing: { redraw: () => (redraws += 1) },
  });
  const pressed = () =>
    [...toolbarRoot.querySelectorAll('button[aria-pressed="true"]')].map((b) => b.textContent);
  return { controller, viewport, lines, boxes, redraws: () => redraws, pressed };
}

const at = (x: number, y: number) => ({
  clientX: x,
  clientY: y,
  button: 0,
  shiftKey: false,
  modKey: false,
});

describe('showToolFeedback', () => {
  it('presses the tool button, sets the cursor and hints the curve tool', () => {
    const { controller, viewport, lines, pressed } = setup();
    expect(pressed()).toEqual(['Add']);
    controller.setTool('curve');
    expect(pressed()).toEqual(['Curve']);
    expect(viewport.dataset.tool).toBe('curve');
    expect(lines).toEqual([`idle: ${CURVE_HINT}`]);
    controller.setTool('select');
    expect(viewport.dataset.tool).toBe('select');
    expect(lines).toHaveLength(1);
  });

  it('redraws for the curve being drawn, and shows the box of a box select', () => {
    const { controller, boxes, redraws } = setup();
    controller.setTool('curve');
    controller.down(at(10, 10));
    controller.up(at(10, 10), true);
    expect(redraws()).toBe(1);
    controller.setTool('select');
    controller.down(at(0, 0));
    controller.move(at(20, 30), true);
    controller.up(at(20, 30), true);
    expect(boxes).toEqual([{ left: 0, top: 0, right: 20, bottom: 30 }, null]);
  });

  it("puts the tools' hints in the status line", () => {
    const { controller, lines } = setup();
    controller.down(at(100, 100));
    controller.up(at(100, 100), true);
    expect(lines).toEqual(['idle: Click inside the box (x -3…3, y -3…3).']);
  });
});
