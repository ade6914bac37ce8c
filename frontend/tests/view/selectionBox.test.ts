// @vitest-environment jsdom
import { describe, expect, it } from 'vitest';
import { SelectionBox } from '../../src/view/selectionBox';

describe('SelectionBox', () => {
  it('places the box in the container from client coordinates, and hides it', () => {
    const container = document.createElement('main');
    const box = container.appendChild(document.createElement('div'));
    box.hidden = true;
    // the container's place on the page, as the browser would lay it out
    container.getBoundingClientRect = () => ({ left: 100, top: 50 }) as DOMRect;
    const view = new SelectionBox(box, container);
    view.show({ left: 120, top: 60, right: 170, bottom: 140 });
    expect(box.hidden).toBe(false);
    const { left, top, width, height } = box.style;
    expect({ left, top, width, height }).toEqual({
      left: '20px',
      top: '10px',
      width: '50px',
      height: '80px',
    });
    view.show(null);
    expect(box.hidden).toBe(true);
  });
});
