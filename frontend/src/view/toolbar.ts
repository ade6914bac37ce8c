/** The tool bar: tools (select, add, curve), undo / redo, help. Buttons carry tooltips (title). */
import type { Tool } from '../interaction/editorController';

export interface ToolbarActions {
  tool(tool: Tool): void;
  undo(): void;
  redo(): void;
  help(): void;
}

const TOOLS: { tool: Tool; label: string; title: string }[] = [
  { tool: 'select', label: 'Select', title: 'Select and move (V): click, Shift+click, drag a box' },
  { tool: 'add', label: 'Add', title: 'Add a particle (A): click in the box' },
  {
    tool: 'curve',
    label: 'Curve',
    title: 'Draw a curve (C): click control points, Enter to finish',
  },
];

export class Toolbar {
  private readonly toolButtons = new Map<Tool, HTMLButtonElement>();
  private readonly undoButton: HTMLButtonElement;
  private readonly redoButton: HTMLButtonElement;

  constructor(root: HTMLElement, actions: ToolbarActions) {
    root.setAttribute('role', 'toolbar');
    root.setAttribute('aria-label', 'tools');
    const button = (label: string, title: string, onClick: () => void) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = label;
      b.title = title;
      b.addEventListener('click', onClick);
      root.appendChild(b);
      return b;
    };
    for (const t of TOOLS)
      this.toolButtons.set(
        t.tool,
        button(t.label, t.title, () => actions.tool(t.tool)),
      );
    this.undoButton = button('Undo', 'Undo (Ctrl+Z)', () => actions.undo());
    this.redoButton = button('Redo', 'Redo (Ctrl+Shift+Z)', () => actions.redo());
    button('?', 'Keyboard shortcuts (?)', () => actions.help());
    this.setHistory(false, false);
  }

  setTool(tool: Tool): void {
    for (const [t, b] of this.toolButtons) b.setAttribute('aria-pressed', String(t === tool));
  }

  setHistory(canUndo: boolean, canRedo: boolean): void {
    this.undoButton.disabled = !canUndo;
    this.redoButton.disabled = !canRedo;
  }
}
