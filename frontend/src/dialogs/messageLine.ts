/**
 * The dialogs' messages: each one goes to the editor's `notify` (the status line, the page's one
 * place for messages). `element` keeps the last one as text (an alert for errors) for the
 * dialogs' own state and tests; it stays hidden, so that a message is shown once and never
 * widens the toolbar row it sits in.
 */
import type { DialogContext } from './context';
import { h } from '../view/dom';

export type MessageKind = 'info' | 'error';

export class MessageLine {
  readonly element: HTMLParagraphElement;

  constructor(
    doc: Document,
    private readonly notify: DialogContext['notify'],
  ) {
    this.element = h(doc, 'p', {
      class: 'jf-message',
      'data-testid': 'dialogs-message',
      role: 'status',
      'aria-live': 'polite',
    });
    this.element.hidden = true;
  }

  show(message: string, kind: MessageKind = 'info'): void {
    this.element.textContent = message;
    this.element.dataset.kind = kind;
    this.element.setAttribute('role', kind === 'error' ? 'alert' : 'status');
    this.notify(message, kind);
  }

  /** The message of any thrown value (ApiError.describe() when it has one). */
  error(prefix: string, error: unknown): void {
    const described =
      typeof (error as { describe?: unknown })?.describe === 'function'
        ? (error as { describe(): string }).describe()
        : ((error as Error)?.message ?? String(error));
    this.show(`${prefix}: ${described}`, 'error');
  }
}
