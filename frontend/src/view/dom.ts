/**
 * Tiny DOM builders (the dialogs use them). Text is always inserted as text nodes (`textContent`),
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
