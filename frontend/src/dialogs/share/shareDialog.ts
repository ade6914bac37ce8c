/**
 * Share: the library link `/p/<id>` of the open preset (and of exactly this version), which only
 * lets others view it and save a copy; when this browser holds the preset's edit token, its edit
 * link (editLink.ts), which lets another browser change it; and the offline "link with the scene
 * in the URL" (shared/schema/share-url.md). Links are shown as text in read-only inputs with Copy
 * buttons. Built once per page, the dialog also takes the token of the edit link the page was
 * opened with, before the start route loads the preset.
 */
import type { DialogContext } from '../context';
import type { CurrentPreset, PresetRef } from '../currentPreset';
import { append, button, h, labelled, replaceChildren } from '../../view/dom';
import { dialogShell, openDialog } from '../shell';
import type { MessageLine } from '../messageLine';
import { type EditTokens, pageTokens } from '../../api/presetsTokens';
import { claimEditLink, editLink } from './editLink';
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
    private readonly tokens: EditTokens = pageTokens(),
  ) {
    const view = doc.defaultView;
    if (view !== null) claimEditLink(view.location, view.history, tokens);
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
    const token = this.tokens.get(ref.id);
    replaceChildren(
      this.library,
      h(doc, 'p', {}, `"${ref.name}", version ${ref.version}`),
      this.linkField(
        'Share link (latest version, view only)',
        absoluteUrl(this.origin, ref.shareUrl),
        'share-link',
      ),
      this.linkField(
        `Link to version ${ref.version} (view only)`,
        absoluteUrl(this.origin, ref.versionShareUrl),
        'share-version-link',
      ),
      h(
        doc,
        'p',
        { class: 'jf-hint' },
        'Whoever opens a share link can view the preset and save a copy of their own, not change ' +
          'it.',
      ),
      token === null
        ? h(
            doc,
            'p',
            { class: 'jf-hint', 'data-testid': 'edit-link-missing' },
            'This browser cannot change this preset (it holds no edit token for it), so it has ' +
              'no edit link to give.',
          )
        : this.linkField(
            'Edit link: whoever opens it can rename, change and delete this preset',
            editLink(this.origin, ref.shareUrl, token),
            'edit-link',
            'Copy edit link',
          ),
    );
  }

  private linkField(label: string, url: string, testId: string, copyLabel = 'Copy'): HTMLElement {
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
      button(doc, copyLabel, () => void this.copy(url, input)),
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
