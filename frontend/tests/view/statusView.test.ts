// @vitest-environment jsdom
import { describe, expect, it } from 'vitest';
import { StatusView } from '../../src/view/statusView';

describe('StatusView', () => {
  it('shows errors as an alert and other states as a polite status', () => {
    const root = document.createElement('p');
    document.body.appendChild(root);
    const view = new StatusView(root);
    expect(root.getAttribute('aria-live')).toBe('polite');
    expect(view.kind).toBe('idle');

    view.show('error', 'server error 500: internal server error');
    expect(root.getAttribute('role')).toBe('alert');
    expect(root.dataset.state).toBe('error');
    expect(root.textContent).toBe('server error 500: internal server error');

    view.show('ready', '12 streamlines');
    expect(root.getAttribute('role')).toBe('status');
    expect(view.kind).toBe('ready');
    expect(root.textContent).toBe('12 streamlines');
  });

  it('leaves the DOM alone when the same line is shown again (no relayout per streamline ' +
      'batch)', async () => {
    const root = document.createElement('p');
    document.body.appendChild(root);
    const view = new StatusView(root);
    view.show('busy', 'Tracing streamlines… 8 preview lines so far');
    const records: MutationRecord[] = [];
    const observer = new MutationObserver((list) => records.push(...list));
    observer.observe(root, {
      attributes: true,
      childList: true,
      characterData: true,
      subtree: true,
    });
    view.show('busy', 'Tracing streamlines… 8 preview lines so far');
    await Promise.resolve();
    expect(observer.takeRecords().length + records.length).toBe(0);
    view.show('ready', '35 streamlines');
    expect(observer.takeRecords().length).toBeGreaterThan(0);
    expect(root.textContent).toBe('35 streamlines');
    observer.disconnect();
  });

  it('keeps an error through progress lines until a newer message or the dismiss button', () => {
    const root = document.body.appendChild(document.createElement('p'));
    const view = new StatusView(root);
    const dismiss = root.querySelector('button') as HTMLButtonElement;
    expect(dismiss.hidden).toBe(true);
    view.show('error', 'Export failed: server error 500');
    view.show('busy', 'Tracing streamlines…');
    expect(view.kind).toBe('busy');
    expect(root.textContent).toBe('Export failed: server error 500');
    expect(root.dataset.state).toBe('error');
    expect(dismiss.hidden).toBe(false);
    view.show('ready', '12 streamlines');
    expect(root.textContent).toBe('12 streamlines');
    expect(dismiss.hidden).toBe(true);

    view.show('error', 'Cannot open the preset');
    view.show('busy', 'Tracing streamlines…');
    dismiss.click();
    expect(root.textContent).toBe('Tracing streamlines…');
    expect(root.dataset.state).toBe('busy');
    expect(root.getAttribute('role')).toBe('status');
  });

  it('keeps a warning through the progress and result of its edit, until superseded', () => {
    const root = document.body.appendChild(document.createElement('p'));
    const view = new StatusView(root);
    const dismiss = root.querySelector('button') as HTMLButtonElement;
    const kept = 'Kept inside the box: make the box larger (scene panel, Bounds) to go further.';
    view.show('busy', 'Tracing streamlines…');
    view.show('warning', kept);
    // the drag's next revisions trace and finish behind it
    view.show('busy', 'Tracing streamlines… 40 lines so far');
    view.show('ready', '35 streamlines');
    expect(root.textContent).toBe(kept);
    expect(root.dataset.notice).toBe('warning');
    expect(root.dataset.state).toBe('ready'); // what the app does goes on behind it
    expect(root.getAttribute('role')).toBe('status');
    expect(dismiss.hidden).toBe(false);
    expect(view.kind).toBe('ready');
    // dismissed: the newest line behind it
    dismiss.click();
    expect(root.textContent).toBe('35 streamlines');
    expect(root.dataset.notice).toBe('');

    // a hint of the next action supersedes it, and so do a newer warning and an error
    view.show('warning', kept);
    view.show('idle', 'Click inside the box (x -3…3, y -2…2).');
    expect(root.textContent).toBe('Click inside the box (x -3…3, y -2…2).');
    expect(dismiss.hidden).toBe(true);
    view.show('warning', kept);
    view.show('warning', 'Another warning');
    expect(root.textContent).toBe('Another warning');
    view.show('error', 'server error 500');
    expect(root.dataset.state).toBe('error');
    expect(root.dataset.notice).toBe('error');
    view.show('warning', kept);
    expect(root.textContent).toBe(kept);
  });
});
