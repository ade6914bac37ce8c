/** Keyboard shortcuts of the editor: one table, read by the key handler and the help overlay. */

export type EditorAction =
  | 'tool-select'
  | 'tool-add'
  | 'tool-curve'
  | 'tool-smoke'
  | 'delete'
  | 'duplicate'
  | 'undo'
  | 'redo'
  | 'finish-curve'
  | 'cancel'
  | 'toggle-snap'
  | 'help';

export interface Shortcut {
  readonly action: EditorAction;
  /** Keys as shown to the user. */
  readonly keys: string;
  readonly description: string;
}

export const SHORTCUTS: readonly Shortcut[] = [
  {
    action: 'tool-select',
    keys: 'V',
    description: 'Select tool: click, Shift+click, drag a box; drag to move',
  },
  { action: 'tool-add', keys: 'A', description: 'Add tool: click to add a particle' },
  {
    action: 'tool-curve',
    keys: 'C',
    description: 'Curve tool: click control points, Enter to finish',
  },
  {
    action: 'tool-smoke',
    keys: 'S',
    description: 'Smoke tool (2D): click to place a puff of the smoke preview',
  },
  { action: 'finish-curve', keys: 'Enter', description: 'Finish the curve being drawn' },
  { action: 'cancel', keys: 'Esc', description: 'Cancel the curve or drag; close this help' },
  { action: 'delete', keys: 'Delete', description: 'Delete the selection' },
  { action: 'duplicate', keys: 'Ctrl+D', description: 'Duplicate the selection' },
  { action: 'undo', keys: 'Ctrl+Z', description: 'Undo' },
  { action: 'redo', keys: 'Ctrl+Shift+Z', description: 'Redo (also Ctrl+Y)' },
  {
    action: 'toggle-snap',
    keys: 'G',
    description: 'Grid snap on / off for placing and dragging (step in the scene panel)',
  },
  { action: 'help', keys: '?', description: 'Show or hide this list' },
];

export interface KeyLike {
  readonly key: string;
  readonly ctrlKey: boolean;
  readonly metaKey: boolean;
  readonly shiftKey: boolean;
  readonly altKey: boolean;
}

/** The action of a key press, or null. Plain letters only without modifiers. */
export function actionForKey(event: KeyLike): EditorAction | null {
  const key = event.key.length === 1 ? event.key.toLowerCase() : event.key;
  const mod = event.ctrlKey || event.metaKey;
  if (event.altKey) return null;
  if (mod) {
    if (key === 'z') return event.shiftKey ? 'redo' : 'undo';
    if (key === 'y') return 'redo';
    if (key === 'd') return 'duplicate';
    return null;
  }
  switch (key) {
    case 'v':
      return 'tool-select';
    case 'a':
      return 'tool-add';
    case 'c':
      return 'tool-curve';
    case 's':
      return 'tool-smoke';
    case 'g':
      return 'toggle-snap';
    case 'Delete':
    case 'Backspace':
      return 'delete';
    case 'Enter':
      return 'finish-curve';
    case 'Escape':
      return 'cancel';
    case '?':
      return 'help';
    default:
      return null;
  }
}

/** Whether key presses aimed at `target` belong to a form field rather than to the editor. */
export function isTextEntry(target: unknown): boolean {
  const el = target as { tagName?: string; isContentEditable?: boolean; type?: string } | null;
  if (!el || typeof el.tagName !== 'string') return false;
  const tag = el.tagName.toUpperCase();
  if (tag === 'TEXTAREA' || tag === 'SELECT' || el.isContentEditable) return true;
  return (
    tag === 'INPUT' && !['checkbox', 'radio', 'button', 'range'].includes(String(el.type ?? 'text'))
  );
}
