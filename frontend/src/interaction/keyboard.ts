/** The editor's key presses: a shortcut pressed outside a form field runs its editor action. */
import { type ActionContext, runEditorAction } from './editorActions';
import { actionForKey, isTextEntry } from './shortcuts';

/** Listen on `target` (the window); an action that fails reports its message to `onError`. */
export function listenForShortcuts(
  target: Pick<EventTarget, 'addEventListener'>,
  ctx: ActionContext,
  onError: (message: string) => void,
): void {
  target.addEventListener('keydown', (event) => {
    const key = event as KeyboardEvent;
    if (isTextEntry(key.target)) return;
    const action = actionForKey(key);
    if (!action) return;
    key.preventDefault();
    try {
      runEditorAction(action, ctx);
    } catch (error) {
      onError((error as Error).message);
    }
  });
}
