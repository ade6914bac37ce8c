/**
 * Share: the library link `/p/<id>` of the open preset (and of exactly this version), and the
 * offline "link with the scene in the URL" (shared/schema/share-url.md). Links are shown as text
 * in read-only inputs with Copy buttons.
 */
import type { DialogContext } from '../context';
import type { CurrentPreset, PresetRef } from '../currentPreset';
import { append, button, h, labelled, replaceChildren } from '../../view/dom';
import { dialogShell, openDialog } from '../shell';
import type { MessageLine } from '../messageLine';
import { absoluteUrl, sceneLink } from './shareUrl';

export interface ClipboardLike {
  writeText(text: string): Promise<void>;
}

export class ShareDialog {
  readonly dialog: HTMLDialogElement;
  private readonly library: HTMLElement;
  private readonly sceneSection: HTMLElement;

  constructor(
    private readonly doc: Document,
    private readonly ctx: DialogContext,
    private readonly current: CurrentPreset,
    private readonly messages: MessageLine,
    private readonly origin: string,
    private readonly clipboard: ClipboardLike | null,
    private readonly onSave: () => void,
  ) {
    const { dialog, body } = dialogShell(doc, 'Share', 'share-dialog');
    this.dialog = dialog;
    this.library = h(doc, 'div', { class: 'jf-share-library' });
    this.sceneSection = h(doc, 'div', { class: 'jf-share-scene' });
    append(
      body,
      h(doc, 'h3', {}, 'Library link'),
      this.library,
      h(doc, 'h3', {}, 'Link with the scene in the URL'),
      h(
        doc,
        'p',
        { class: 'jf-hint' },
        'Works without the library (offline, another Jetfield); only for small scenes.',
      ),
      button(doc, 'Copy link with the scene in the URL', () => void this.makeSceneLink()),
      this.sceneSection,
    );
    current.onChange(() => this.renderLibrary());
  }

  open(): void {
    this.renderLibrary();
    replaceChildren(this.sceneSection);
    openDialog(this.dialog);
  }

  private renderLibrary(): void {
    const doc = this.doc;
    const ref: PresetRef | null = this.current.get();
    if (ref === null) {
      replaceChildren(
        this.library,
        h(
          doc,
          'p',
          { class: 'jf-hint' },
          'Save the scene to the library to get a link colleagues can open.',
        ),
        button(doc, 'Save to library…', () => this.onSave()),
      );
      return;
    }
    replaceChildren(
      this.library,
      h(doc, 'p', {}, `"${ref.name}", version ${ref.version}`),
      this.linkField(
        'Share link (latest version)',
        absoluteUrl(this.origin, ref.shareUrl),
        'share-link',
      ),
      this.linkField(
        `Link to version ${ref.version}`,
        absoluteUrl(this.origin, ref.versionShareUrl),
        'share-version-link',
      ),
    );
  }

  private linkField(label: string, url: string, testId: string): HTMLElement {
    const doc = this.doc;
    const input = h(doc, 'input', {
      type: 'text',
      readonly: true,
      'data-testid': testId,
      spellcheck: 'false',
    });
    input.value = url;
    input.addEventListener('focus', () => input.select());
    return h(
      doc,
      'div',
      { class: 'jf-link' },
      labelled(doc, label, input),
      button(doc, 'Copy', () => void this.copy(url, input)),
    );
  }

  private async makeSceneLink(): Promise<void> {
    try {
      const result = await sceneLink(this.ctx.getScene(), `${this.origin}/`);
      if (!result.ok) {
        replaceChildren(
          this.sceneSection,
          h(
            this.doc,
            'p',
            { class: 'jf-error', role: 'alert', 'data-testid': 'scene-link-error' },
            result.message,
          ),
        );
        this.messages.show(result.message, 'error');
        return;
      }
      const field = this.linkField(
        `Scene link (${result.payloadLength} characters)`,
        result.url,
        'scene-link',
      );
      replaceChildren(this.sceneSection, field);
      await this.copy(result.url, field.querySelector('input'));
    } catch (error) {
      this.messages.error('Cannot make a scene link', error);
    }
  }

  private async copy(text: string, input: HTMLInputElement | null): Promise<void> {
    try {
      if (this.clipboard === null) throw new Error('no clipboard');
      await this.clipboard.writeText(text);
      this.messages.show('Link copied to the clipboard');
    } catch {
      input?.focus();
      input?.select();
      this.messages.show(
        'Could not copy automatically: the link is selected, press Ctrl+C to copy it',
      );
    }
  }
}
