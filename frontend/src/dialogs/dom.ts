/**
 * Tiny DOM builders for the dialogs. Text is always inserted as text nodes (`textContent`),
 * never parsed as HTML, so names and descriptions typed by users cannot inject markup.
 */

export type Child = Node | string | number | null | undefined | false;
export type Attributes = Record<string, string | number | boolean | null | undefined>;

/**
 * Create `<tag>` in `doc` with attributes (false/null/undefined skipped, true = "") and children.
 */
export function h<K extends keyof HTMLElementTagNameMap>(
  doc: Document,
  tag: K,
  attributes: Attributes = {},
  ...children: Child[]
): HTMLElementTagNameMap[K] {
  const element = doc.createElement(tag);
  for (const [name, value] of Object.entries(attributes)) {
    if (value === false || value === null || value === undefined) continue;
    element.setAttribute(name, value === true ? '' : String(value));
  }
  append(element, ...children);
  return element;
}

/** Append children; strings and numbers become text nodes. */
export function append(parent: Node, ...children: Child[]): void {
  const doc = parent.ownerDocument ?? (parent as Document);
  for (const child of children) {
    if (child === null || child === undefined || child === false) continue;
    parent.appendChild(
      typeof child === 'string' || typeof child === 'number'
        ? doc.createTextNode(String(child))
        : child,
    );
  }
}

/** Remove every child of `parent`, then append `children`. */
export function replaceChildren(parent: Node, ...children: Child[]): void {
  while (parent.firstChild) parent.removeChild(parent.firstChild);
  append(parent, ...children);
}

/** A button with a text label and a click handler. */
export function button(
  doc: Document,
  label: string,
  onClick: () => void,
  attributes: Attributes = {},
): HTMLButtonElement {
  const element = h(doc, 'button', { type: 'button', ...attributes }, label);
  element.addEventListener('click', onClick);
  return element;
}

/** A labelled control: `<label>text <control></label>`. */
export function labelled(doc: Document, text: string, control: HTMLElement): HTMLLabelElement {
  return h(doc, 'label', {}, h(doc, 'span', {}, text), control);
}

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
  append(
    dialog,
    h(doc, 'header', { class: 'jf-dialog-header' }, h(doc, 'h2', {}, title), close),
    body,
  );
  return { dialog, body };
}

/** A short date and time for lists ("2026-12-14 05:42"), from an ISO string. */
export function shortDate(iso: string): string {
  const date = new Date(iso);
  if (Number.isNaN(date.getTime())) return iso;
  const pad = (n: number) => String(n).padStart(2, '0');
  return `${date.getFullYear()}-${pad(date.getMonth() + 1)}-${pad(date.getDate())} ` +
      `${pad(date.getHours())}:${pad(date.getMinutes())}`;
}
