/** The frame every dialog shares: a modal <dialog> with a heading, a close button and a body. */
import { append, button, h } from '../view/dom';

/** Show a <dialog> modally (jsdom has no showModal: fall back to the open attribute). */
export function openDialog(dialog: HTMLDialogElement): void {
  if (dialog.open) return;
  if (typeof dialog.showModal === 'function') dialog.showModal();
  else dialog.setAttribute('open', '');
}

export function closeDialog(dialog: HTMLDialogElement): void {
  if (typeof dialog.close === 'function') dialog.close();
  else dialog.removeAttribute('open');
}

/** A <dialog> with a heading, a close button and a body section; returns both. */
export function dialogShell(
  doc: Document,
  title: string,
  testId: string,
): { dialog: HTMLDialogElement; body: HTMLElement } {
  const body = h(doc, 'section', { class: 'jf-dialog-body' });
  const dialog = h(doc, 'dialog', {
    class: 'jf-dialog',
    'data-testid': testId,
    'aria-label': title,
  });
  const close = button(doc, 'Close', () => closeDialog(dialog), {
    class: 'jf-close',
    'aria-label': `Close ${title}`,
  });
  // Esc closes every dialog: handled here, before the editor's shortcuts on the window take the
  // key (their Escape cancels a tool and would prevent the dialog's own close)
  dialog.addEventListener('keydown', (event) => {
    if (event.key !== 'Escape') return;
    event.stopPropagation();
    event.preventDefault();
    closeDialog(dialog);
  });
  append(
    dialog,
    h(doc, 'header', { class: 'jf-dialog-header' }, h(doc, 'h2', {}, title), close),
    body,
  );
  return { dialog, body };
}
