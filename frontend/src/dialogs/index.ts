/**
 * The dialogs (gallery, preset library, save, share, file import/export, field export, field
 * projection) behind a toolbar in `root`, and the start route: `/p/<id>[?v=<n>]` opens a shared
 * preset read-only until edited, `#s=...` opens a scene carried in the link. main.ts calls
 * mountDialogs once.
 */
import './dialogs.css';
import type { DialogContext } from './context';
import { CurrentPreset } from './currentPreset';
import { append, button, h } from '../view/dom';
import { ExportDialog } from './export/exportDialog';
import { ExportsClient } from '../api/exportsClient';
import { FileTransfer } from './files/fileTransfer';
import { GalleryDialog } from './gallery/galleryDialog';
import type { FetchLike } from '../api/http';
import type { Sleep } from './jobs/jobWatcher';
import { MessageLine } from './messageLine';
import { PresetsClient } from '../api/presetsClient';
import { PresetsDialog } from './presets/presetsDialog';
import { ProjectClient } from '../api/projectClient';
import { ProjectDialog } from './project/projectDialog';
import { SaveDialog } from './presets/saveDialog';
import { SceneLoader } from './sceneLoader';
import { type ClipboardLike, ShareDialog } from './share/shareDialog';
import { decodeScenePayload } from './share/shareUrl';
import { type LocationLike, parseStartRoute } from './share/startRoute';

export type { DialogContext } from './context';

/** Seams for tests; the browser defaults are used when left out. */
export interface MountOptions {
  fetch?: FetchLike;
  /** The page URL read at start (default `window.location`). */
  location?: LocationLike & { readonly origin: string };
  clipboard?: ClipboardLike | null;
  /** Where files may be dropped (default the document's body). */
  dropTarget?: HTMLElement;
  /** Waits between job polls. */
  sleep?: Sleep;
}

export interface MountedDialogs {
  dispose(): void;
  openGallery(): void;
  /** Settles once the start route (share link or scene link) is handled. */
  readonly ready: Promise<void>;
}

export function mountDialogs(
  root: HTMLElement,
  ctx: DialogContext,
  options: MountOptions = {},
): MountedDialogs {
  const doc = root.ownerDocument;
  const view = doc.defaultView;
  const location = options.location ??
    view?.location ?? { pathname: '/', search: '', hash: '', origin: '' };
  const clipboard =
    options.clipboard !== undefined ? options.clipboard : (view?.navigator.clipboard ?? null);
  const presets = new PresetsClient({ fetch: options.fetch });
  const exportsClient = new ExportsClient({ fetch: options.fetch });
  const current = new CurrentPreset();
  const messages = new MessageLine(doc, (message, kind) => ctx.notify(message, kind));
  const loader = new SceneLoader(ctx, current, messages);

  const gallery = new GalleryDialog(doc, presets, loader, messages);
  const library = new PresetsDialog(doc, presets, loader, current, messages);
  const save = new SaveDialog(doc, ctx, presets, current, messages);
  const share = new ShareDialog(doc, ctx, current, messages, location.origin, clipboard, () =>
    save.open(),
  );
  const files = new FileTransfer(doc, ctx, current, loader, options.dropTarget ?? doc.body);
  const exporter = new ExportDialog(doc, ctx, exportsClient, messages, options.sleep);
  const projector = new ProjectDialog(
    doc,
    new ProjectClient({ fetch: options.fetch }),
    loader,
    messages,
    options.sleep,
  );

  const toolbar = h(
    doc,
    'nav',
    { class: 'jf-toolbar', 'aria-label': 'Presets and files' },
    button(doc, 'Gallery', () => void gallery.open()),
    button(doc, 'Presets', () => void library.open()),
    button(doc, 'Save', () => save.open()),
    button(doc, 'Share', () => share.open()),
    button(doc, 'Import', () => files.pick()),
    button(doc, 'Download .jetfield.json', () => files.exportFile()),
    button(doc, 'Export', () => void exporter.open()),
    button(doc, 'Project field', () => projector.open()),
  );
  const dialogs = [
    gallery.dialog,
    library.dialog,
    save.dialog,
    share.dialog,
    exporter.dialog,
    projector.dialog,
  ];
  append(root, toolbar, messages.element, files.input, ...dialogs);

  const route = parseStartRoute(location);
  const ready = (async () => {
    if (route.kind === 'preset') {
      try {
        loader.openPreset(await presets.get(route.id, route.version), true);
      } catch (error) {
        messages.error('Cannot open the shared preset', error);
      }
    } else if (route.kind === 'sceneLink') {
      const decoded = await decodeScenePayload(route.payload);
      if (decoded.ok)
        loader.openScene(decoded.scene, 'Open scene from link', 'the scene from the link');
      else loader.refuse(decoded.message);
    }
  })();

  return {
    ready,
    openGallery() {
      // a share link or scene link takes precedence over the start screen
      if (route.kind === 'none') void gallery.open();
    },
    dispose() {
      exporter.dispose();
      projector.dispose();
      files.dispose();
      toolbar.remove();
      messages.element.remove();
      for (const dialog of dialogs) dialog.remove();
    },
  };
}
