/** Small helpers around Tweakpane 4 shared by the panels. */
import type { BindingApi, FolderApi, TpChangeEvent } from '@tweakpane/core';
import type { Pane } from 'tweakpane';
import type { EditorDocument } from '../model/document';
import type { History } from '../model/history';
import {
  checkNumber,
  formatNumber,
  type NumberRule,
  parseTypedNumber,
  rangeHolding,
  type SliderRange,
  stepForRange,
} from './typedNumber';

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

export interface NumberFieldParams {
  label: string;
  tooltip?: string;
  /** What a typed value must be (a refused value leaves the field unchanged, and says why). */
  rule?: NumberRule;
  /** The slider's range, read again on every `fit` (it follows the scene). No slider if absent. */
  range?: () => SliderRange;
  /** What an arrow key adds (never a grid the value snaps to); by default a step of the range. */
  keyScale?: number;
}

/** A bound number field: `fit` grows its slider to the current range and value. */
export interface NumberField {
  readonly binding: BindingApi;
  fit(): void;
}

/** A refusal shown right below its field until the next accepted value. */
function fieldMessage(binding: BindingApi): {
  show(text: string): void;
  clear(): void;
} {
  const el = document.createElement('p');
  el.className = 'panel-note field-message';
  el.setAttribute('role', 'alert');
  return {
    show(text) {
      el.textContent = text;
      if (!el.isConnected) binding.element.after(el);
    },
    clear() {
      el.remove();
    },
  };
}

/**
 * Bind the number `obj[key]` without any Tweakpane constraint but the slider's own range (no
 * `step`: Tweakpane snaps to the field's first value plus steps). A typed value is read from the
 * text itself, checked against `rule` and handed to `onChange` exactly as typed (`last` true);
 * the slider and the arrow keys report their values as usual. Call `fit` before each refresh so
 * the slider holds the value (showing a value never clamps it).
 */
export function bindNumber<T extends object, K extends keyof T>(
  parent: Container,
  obj: T,
  key: K,
  params: NumberFieldParams,
  onChange: (value: number, last: boolean) => void,
  isSyncing: () => boolean,
): NumberField {
  const record = obj as Record<K, number>;
  const rule = params.rule ?? {};
  const keyScale = params.keyScale ?? (params.range ? stepForRange(params.range()) : 0.05);
  const range = () => rangeHolding(params.range!(), record[key]);
  const binding = parent.addBinding(obj, key, {
    label: params.label,
    format: formatNumber,
    keyScale,
    pointerScale: keyScale / 10,
    ...(params.range ? range() : {}),
  } as never) as BindingApi;
  if (params.tooltip) binding.element.title = params.tooltip;
  const message = fieldMessage(binding);
  let lastValid = record[key];
  let reverting = false;
  const accept = (value: number, last: boolean) => {
    message.clear();
    lastValid = value;
    record[key] = value;
    onChange(value, last);
  };
  const holdValue = () => {
    if (!params.range) return;
    const slider = binding as unknown as SliderRange;
    const { min, max } = range();
    slider.min = min;
    slider.max = max;
  };
  /** Tweakpane's copy of the value follows `obj` again (its change events are not edits). */
  const reread = () => {
    holdValue();
    reverting = true;
    binding.refresh();
    reverting = false;
  };
  const refuse = (why: string) => {
    message.show(`${params.label} ${why}; kept ${formatNumber(lastValid)}`);
    record[key] = lastValid;
    reread();
  };
  // typed text: read before Tweakpane parses it (its parser ignores text and clamps)
  binding.element.addEventListener(
    'change',
    (ev) => {
      const input = ev.target;
      if (!(input instanceof HTMLInputElement)) return;
      ev.stopPropagation();
      const parsed = parseTypedNumber(input.value, rule);
      if (parsed.ok) {
        accept(parsed.value, true);
        reread();
      } else refuse(parsed.message);
      input.value = formatNumber(record[key]);
    },
    true,
  );
  binding.on('change', (ev: TpChangeEvent<unknown>) => {
    if (isSyncing() || reverting) return;
    // the slider and the arrow keys: 12 digits hide float noise (0.1 + 0.05)
    let value = Number((ev.value as number).toPrecision(12));
    if (rule.integer) value = Math.round(value);
    const checked = checkNumber(value, rule);
    if (checked.ok) accept(value, ev.last);
    else refuse(checked.message);
  });
  const fit = () => {
    lastValid = record[key];
    holdValue();
  };
  return { binding, fit };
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
