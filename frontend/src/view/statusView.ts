/**
 * The status line, the page's one place for messages: what the app is doing, the result of the
 * last action, a warning or an error. Warnings and errors are notices: one stays (with a dismiss
 * button) until it is dismissed or superseded, while the lines behind it keep changing unseen.
 * An error is superseded by any newer message but progress ('busy'); a warning (e.g. a drag that
 * was kept inside the box) only by a newer warning, error or hint ('idle', the next action's),
 * since the progress and result of the very edit it warns about follow it at once.
 *
 * data-state is the kind of line shown, but a warning's is the state behind it (busy, ready: what
 * the app is doing goes on) with data-notice="warning"; an error's is 'error'.
 */

export type StatusKind = 'idle' | 'busy' | 'ready' | 'warning' | 'error';
type NoticeKind = 'warning' | 'error';

export class StatusView {
  private readonly text: HTMLSpanElement;
  private readonly dismiss: HTMLButtonElement;
  private state: StatusKind = 'idle';
  /** The last line that is not a notice. */
  private line = '';
  private notice: { kind: NoticeKind; text: string } | null = null;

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
      this.notice = null;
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
    if (kind === 'error' || kind === 'warning') {
      this.notice = { kind, text };
    } else {
      this.line = text;
      const supersedes = kind === 'idle' || (kind === 'ready' && this.notice?.kind === 'error');
      if (supersedes && text !== '') this.notice = null;
    }
    this.render();
  }

  /** The state last shown (a notice may still be on screen while the app is busy). */
  get kind(): StatusKind {
    return this.state;
  }

  private render(): void {
    const notice = this.notice;
    const behind = this.state === 'error' || this.state === 'warning' ? 'idle' : this.state;
    const kind: StatusKind = notice?.kind === 'error' ? 'error' : behind;
    const noticed = notice?.kind ?? '';
    const text = notice?.text ?? this.line;
    const data = this.root.dataset;
    // unchanged (the same progress line for every batch of a drag): touch nothing, no relayout
    if (data.state === kind && data.notice === noticed && this.text.textContent === text) return;
    data.state = kind;
    data.notice = noticed;
    this.root.setAttribute('role', kind === 'error' ? 'alert' : 'status');
    this.text.textContent = text;
    this.dismiss.hidden = notice === null;
    // the line may be cut short (style.css): the whole text on hover
    this.root.title = text;
  }
}
