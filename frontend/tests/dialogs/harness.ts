/** A mounted dialogs instance over a fake server and a recording DialogContext (jsdom). */
import { vi } from 'vitest';
import type { DialogContext } from '../../src/dialogs/context';
import { type MountOptions, mountDialogs } from '../../src/dialogs/index';
import type { JetfieldScene } from '../../src/model/generated/scene';
import { fakeServer } from './fixtures';

export function mount(
  routes: Parameters<typeof fakeServer>[0],
  scene: JetfieldScene,
  options: Partial<MountOptions> = {},
) {
  document.body.replaceChildren();
  const root = document.createElement('div');
  document.body.appendChild(root);
  const server = fakeServer(routes);
  const state = { scene };
  const ctx = {
    getScene: () => state.scene,
    replaceScene: vi.fn((next: JetfieldScene) => {
      state.scene = next;
    }),
    setReadOnlyUntilEdited: vi.fn(),
    notify: vi.fn(),
    captureThumbnail: vi.fn(async () => null),
  } satisfies DialogContext;
  const mounted = mountDialogs(root, ctx, {
    fetch: server.fetch,
    location: { pathname: '/', search: '', hash: '', origin: 'http://jet.test' },
    clipboard: { writeText: vi.fn(async () => undefined) },
    // a macrotask, so that polling loops let timers (vi.waitFor, test timeouts) run
    sleep: () => new Promise<void>((resolve) => setTimeout(resolve, 0)),
    ...options,
  });
  return { root, server, ctx, state, mounted };
}

/** The first `selector` element whose text is exactly `text`. */
export function byText<E extends Element = HTMLElement>(
  root: ParentNode,
  selector: string,
  text: string,
): E {
  const found = Array.from(root.querySelectorAll<E>(selector)).find(
    (el) => el.textContent?.trim() === text,
  );
  if (found === undefined) throw new Error(`no ${selector} with text ${JSON.stringify(text)}`);
  return found;
}

export function dialog(root: ParentNode, testId: string): HTMLDialogElement {
  const el = root.querySelector<HTMLDialogElement>(`[data-testid="${testId}"]`);
  if (el === null) throw new Error(`no dialog ${testId}`);
  return el;
}

/** Drop `file` onto the page as a browser would. */
export function dropFile(target: EventTarget, file: File): Event {
  const event = new Event('drop', { bubbles: true, cancelable: true });
  Object.defineProperty(event, 'dataTransfer', {
    value: { types: ['Files'], files: [file], dropEffect: 'none' },
  });
  target.dispatchEvent(event);
  return event;
}

/** The element matching `selector`; throws while it is missing (for vi.waitFor). */
export function found<E extends Element = HTMLElement>(root: ParentNode, selector: string): E {
  const el = root.querySelector<E>(selector);
  if (el === null) throw new Error(`no element ${selector}`);
  return el;
}
