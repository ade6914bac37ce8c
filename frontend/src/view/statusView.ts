/**
 * The status line, the page's one place for messages: what the app is doing, the result of the
 * last action, or an error. An error stays (with a dismiss button) until it is dismissed or a
 * newer message supersedes it; progress lines ('busy') do not, they wait behind it.
 */

export type StatusKind = 'idle' | 'busy' | 'ready' | 'error';

export class StatusView {
  private readonly text: HTMLSpanElement;
  private readonly dismiss: HTMLButtonElement;
  private state: StatusKind = 'idle';
  /** The last line that is not an error. */
  private line = '';
  private error: string | null = null;

  constructor(private readonly root: HTMLElement) {
    root.setAttribute('aria-live', 'polite');
    const doc = root.ownerDocument;
    this.text = doc.createElement('span');
    this.text.className = 'status-text';
    this.dismiss = doc.createElement('button');
    this.dismiss.type = 'button';
    this.dismiss.className = 'status-dismiss';
    this.dismiss.setAttribute('aria-label', 'Dismiss the message');
    this.dismiss.title = 'Dismiss';
    this.dismiss.hidden = true;
    this.dismiss.addEventListener('click', () => {
      this.error = null;
      this.render();
    });
    root.replaceChildren(this.text, this.dismiss);
    this.render();
  }

  /**
   * Errors are announced as alerts (role="alert") and styled apart; other states are plain status.
   */
  show(kind: StatusKind, text: string): void {
    this.state = kind;
    if (kind === 'error') this.error = text;
    else {
      this.line = text;
      if (kind !== 'busy' && text !== '') this.error = null;
    }
    this.render();
  }

  /** The state last shown (an error may still be on screen while the app is busy). */
  get kind(): StatusKind {
    return this.state;
  }

  private render(): void {
    const kind: StatusKind =
      this.error !== null ? 'error' : this.state === 'error' ? 'idle' : this.state;
    const text = this.error ?? this.line;
    // unchanged (the same progress line for every batch of a drag): touch nothing, no relayout
    if (this.root.dataset.state === kind && this.text.textContent === text) return;
    this.root.dataset.state = kind;
    this.root.setAttribute('role', kind === 'error' ? 'alert' : 'status');
    this.text.textContent = text;
    this.dismiss.hidden = this.error === null;
    // the line may be cut short (style.css): the whole text on hover
    this.root.title = text;
  }
}
