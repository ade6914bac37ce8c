// @vitest-environment jsdom
import { describe, expect, it } from 'vitest';
import { EditorController } from '../../src/interaction/editorController';
import { listenForShortcuts } from '../../src/interaction/keyboard';
import { EditorDocument, emptyScene } from '../../src/model/document';
import { History } from '../../src/model/history';

function setup() {
  const doc = new EditorDocument(emptyScene(2));
  const history = new History();
  const view = {
    dim: 2 as const,
    worldToClient: (p: readonly number[]): [number, number] => [p[0], p[1]],
    clientToPlane: (x: number, y: number) => [x, y],
  };
  const controller = new EditorController(doc, history, view);
  const errors: string[] = [];
  const target = document.createElement('div');
  document.body.appendChild(target);
  const help = { visible: false, toggle: () => undefined, hide: () => undefined };
  const finishCurve = () => {
    throw new Error('a curve needs at least 2 control points');
  };
  listenForShortcuts(target, { doc, history, controller, help, finishCurve }, (m) =>
    errors.push(m),
  );
  const press = (key: string, on: EventTarget = target) => {
    const event = new KeyboardEvent('keydown', { key, bubbles: true, cancelable: true });
    on.dispatchEvent(event);
    return event;
  };
  return { controller, errors, target, press };
}

describe('listenForShortcuts', () => {
  it('runs the action of a shortcut and takes the key from the page', () => {
    const { controller, press } = setup();
    const event = press('v');
    expect(controller.tool).toBe('select');
    expect(event.defaultPrevented).toBe(true);
    expect(press('x').defaultPrevented).toBe(false);
  });

  it('leaves keys typed into a form field to the field', () => {
    const { controller, target, press } = setup();
    const input = target.appendChild(document.createElement('input'));
    const event = press('v', input);
    expect(controller.tool).toBe('add');
    expect(event.defaultPrevented).toBe(false);
  });

  it('reports the message of an action that fails', () => {
    const { errors, press } = setup();
    press('c');
    press('Enter');
    expect(errors).toEqual(['a curve needs at least 2 control points']);
  });
});
