/**
 * What the viewport hands the editor's pointer tools: one direction only, view/ depends on
 * interaction/ (the viewport calls a PointerHandler, the toolbar shows a Tool, the help lists the
 * shortcuts) and interaction/ never imports view/ (eslint.config.js refuses it).
 */

/** A pointer event as the tools read it (client coordinates; modKey: Ctrl or Cmd). */
export interface ViewportPointer {
  readonly clientX: number;
  readonly clientY: number;
  readonly button: number;
  readonly shiftKey: boolean;
  readonly modKey: boolean;
}

/**
 * Receives the canvas's pointer gestures before the camera controls; `down` returns true to claim
 * the gesture.
 */
export interface PointerHandler {
  down(event: ViewportPointer): boolean;
  move(event: ViewportPointer, claimed: boolean): void;
  up(event: ViewportPointer, claimed: boolean): void;
  /** The pointer left the view (nothing is under it any more). */
  leave?(): void;
}
