/** Small helpers around Tweakpane 4 shared by the panels. */
import type { BindingApi, FolderApi, TpChangeEvent } from '@tweakpane/core';
import type { Pane } from 'tweakpane';
import type { EditorDocument } from '../model/document';
import type { History } from '../model/history';

export type Container = Pane | FolderApi;

/**
 * Bind `obj[key]` (`params.tooltip` becomes the row's title) and call `onChange(value, last)` for
 * user edits only (not while `isSyncing()`).
 */
export function bind<T extends object, K extends keyof T>(
  parent: Container,
  obj: T,
  key: K,
  params: Record<string, unknown>,
  onChange: (value: T[K], last: boolean) => void,
  isSyncing: () => boolean,
): BindingApi {
  const { tooltip, ...bindingParams } = params;
  const binding = parent.addBinding(obj, key, bindingParams as never) as BindingApi;
  if (typeof tooltip === 'string') binding.element.title = tooltip;
  binding.on('change', (ev: TpChangeEvent<unknown>) => {
    if (isSyncing()) return;
    let value = ev.value as T[K];
    if (typeof value === 'number') {
      // Tweakpane snaps to min + k * step in floating point (0.49999999999999994): keep 12 digits
      value = Number(value.toPrecision(12)) as T[K];
      obj[key] = value;
    }
    onChange(value, ev.last);
  });
  return binding;
}

/** A text line inside the panel root (text only). */
export function note(root: HTMLElement, className: string): HTMLElement {
  const el = document.createElement('p');
  el.className = `panel-note ${className}`;
  root.appendChild(el);
  return el;
}

/**
 * Run a panel edit (`execute` runs its commands). While its control is dragged (`last` false: a
 * slider, an arrow key held) each edit is a gesture step; the last one is an ordinary change that
 * seals the edits as one undo step and ends the gesture.
 */
export function runEdit(
  doc: EditorDocument,
  history: History,
  execute: () => void,
  last: boolean,
): void {
  if (!last) {
    doc.asGestureStep(execute);
    return;
  }
  execute();
  history.seal();
  doc.endGesture();
}
