/**
 * The start screen: the built-in presets (GET /api/gallery) as cards with thumbnails; a click opens
 * one.
 */
import { append, h, replaceChildren } from '../../view/dom';
import { closeDialog, dialogShell, openDialog } from '../shell';
import type { MessageLine } from '../messageLine';
import type { GalleryItem, PresetsClient } from '../../api/presetsClient';
import type { SceneLoader } from '../sceneLoader';

export class GalleryDialog {
  readonly dialog: HTMLDialogElement;
  private readonly list: HTMLElement;
  private readonly doc: Document;

  constructor(
    doc: Document,
    private readonly client: Pick<PresetsClient, 'gallery' | 'galleryScene'>,
    private readonly loader: SceneLoader,
    private readonly messages: MessageLine,
  ) {
    this.doc = doc;
    const { dialog, body } = dialogShell(doc, 'Gallery', 'gallery-dialog');
    this.dialog = dialog;
    this.list = h(doc, 'ul', { class: 'jf-cards', 'aria-label': 'Built-in presets' });
    append(
      body,
      h(
        doc,
        'p',
        { class: 'jf-hint' },
        'Start from a built-in preset, or close this to begin with an empty scene.',
      ),
      this.list,
    );
  }

  /** Show the dialog and (re)load the list. */
  async open(): Promise<void> {
    openDialog(this.dialog);
    replaceChildren(this.list, h(this.doc, 'li', { class: 'jf-hint' }, 'Loading…'));
    try {
      const items = await this.client.gallery();
      replaceChildren(this.list, ...items.map((item) => this.card(item)));
      if (items.length === 0)
        append(
          this.list,
          h(this.doc, 'li', { class: 'jf-hint' }, 'No built-in presets on this server.'),
        );
    } catch (error) {
      replaceChildren(this.list);
      this.messages.error('Cannot load the gallery', error);
    }
  }

  private card(item: GalleryItem): HTMLLIElement {
    const doc = this.doc;
    const open = h(
      doc,
      'button',
      { type: 'button', class: 'jf-card', 'data-testid': 'gallery-item', 'data-slug': item.slug },
      this.thumbnail(item.thumbnailUrl),
      h(doc, 'strong', { class: 'jf-name' }, item.name),
      h(doc, 'span', { class: 'jf-description' }, item.description),
      h(doc, 'span', { class: 'jf-tags' }, `${item.dim}D · ${item.tags.join(', ')}`),
    );
    open.addEventListener('click', () => void this.choose(item));
    return h(doc, 'li', {}, open);
  }

  /**
   * The preview image in a frame that shows a spinner until it has loaded (the server renders a
   * thumbnail on first request, which takes a while), and says so if it cannot.
   */
  private thumbnail(url: string): HTMLElement {
    const doc = this.doc;
    const img = h(doc, 'img', { src: url, alt: '', width: 160, height: 120 });
    const frame = h(
      doc,
      'span',
      { class: 'jf-thumb', 'data-state': 'loading', 'aria-busy': 'true' },
      img,
      h(doc, 'span', { class: 'jf-thumb-status', role: 'status' }, 'Loading preview…'),
    );
    const settle = (state: 'loaded' | 'failed') => {
      frame.dataset.state = state;
      frame.removeAttribute('aria-busy');
      frame.querySelector('.jf-thumb-status')!.textContent =
        state === 'loaded' ? '' : 'No preview';
    };
    if (img.complete && img.naturalWidth > 0) settle('loaded');
    img.addEventListener('load', () => settle('loaded'));
    img.addEventListener('error', () => settle('failed'));
    return frame;
  }

  private async choose(item: GalleryItem): Promise<void> {
    try {
      const entry = await this.client.galleryScene(item.slug);
      if (
        this.loader.openScene(
          entry.scene,
          `Open gallery preset "${entry.name}"`,
          `gallery preset "${entry.name}"`,
        )
      ) {
        closeDialog(this.dialog);
      }
    } catch (error) {
      this.messages.error(`Cannot open "${item.name}"`, error);
    }
  }
}
