/** The rectangle drawn while a box select is dragged, placed over the viewport. */
import type { ScreenRect } from '../interaction/picking';

export class SelectionBox {
  /** `box` is positioned inside `container` (the viewport), which it must be a child of. */
  constructor(
    private readonly box: HTMLElement,
    private readonly container: HTMLElement,
  ) {}

  /** Show the box at `rect` (client coordinates), or hide it (null). */
  show(rect: ScreenRect | null): void {
    this.box.hidden = rect === null;
    if (!rect) return;
    const origin = this.container.getBoundingClientRect();
    Object.assign(this.box.style, {
      left: `${rect.left - origin.left}px`,
      top: `${rect.top - origin.top}px`,
      width: `${rect.right - rect.left}px`,
      height: `${rect.bottom - rect.top}px`,
    });
  }
}
