/** The status line: what the app is doing, or the error the server answered. */

export type StatusKind = 'idle' | 'busy' | 'ready' | 'error';

export class StatusView {
  constructor(private readonly root: HTMLElement) {
    root.setAttribute('aria-live', 'polite');
    this.show('idle', '');
  }

  /**
   * Errors are announced as alerts (role="alert") and styled apart; other states are plain status.
   */
  show(kind: StatusKind, text: string): void {
    // unchanged (the same progress line for every batch of a drag): touch nothing, no relayout
    if (this.root.dataset.state === kind && this.root.textContent === text) return;
    this.root.dataset.state = kind;
    this.root.setAttribute('role', kind === 'error' ? 'alert' : 'status');
    this.root.textContent = text;
    // the line is one line high (style.css) and may be cut short: the whole text on hover
    this.root.title = text;
  }

  get kind(): StatusKind {
    return this.root.dataset.state as StatusKind;
  }
}
