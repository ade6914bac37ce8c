// @vitest-environment jsdom
import { describe, expect, it } from 'vitest';
import { dialogShell, openDialog } from '../../src/dialogs/shell';

describe('dialogShell', () => {
  it('closes on Esc before the window shortcuts see the key (they would prevent it)', () => {
    const { dialog, body } = dialogShell(document, 'Gallery', 'gallery-dialog');
    const card = body.appendChild(document.createElement('button'));
    document.body.appendChild(dialog);
    const seenByWindow: string[] = [];
    const onWindow = (event: KeyboardEvent) => seenByWindow.push(event.key);
    window.addEventListener('keydown', onWindow);
    openDialog(dialog);
    card.dispatchEvent(new KeyboardEvent('keydown', { key: 'a', bubbles: true }));
    expect(dialog.open).toBe(true);
    card.dispatchEvent(new KeyboardEvent('keydown', { key: 'Escape', bubbles: true }));
    expect(dialog.open).toBe(false);
    expect(seenByWindow).toEqual(['a']);
    window.removeEventListener('keydown', onWindow);
  });
});
