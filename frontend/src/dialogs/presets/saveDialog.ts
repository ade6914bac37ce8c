/**
 * Save the open scene to the library: a new preset (name, description, tags, author, thumbnail
 * from the canvas) or, when the scene came from a library preset, its next version.
 */
import type { DialogContext } from '../context';
import { type CurrentPreset, presetRef } from '../currentPreset';
import { append, button, h, labelled } from '../../view/dom';
import { closeDialog, dialogShell, openDialog } from '../shell';
import type { MessageLine } from '../messageLine';
import type { PresetsClient } from '../../api/presetsClient';
import { shrinkThumbnail } from './thumbnail';

/**
 * "Wind, Shot 12 ,, wind" -> ["Wind", "Shot 12", "wind"] (the server lower-cases and
 * de-duplicates).
 */
export function parseTags(text: string): string[] {
  return text
    .split(',')
    .map((t) => t.trim())
    .filter((t) => t.length > 0);
}

export class SaveDialog {
  readonly dialog: HTMLDialogElement;
  private readonly name: HTMLInputElement;
  private readonly description: HTMLTextAreaElement;
  private readonly tags: HTMLInputElement;
  private readonly author: HTMLInputElement;
  private readonly saveNew: HTMLButtonElement;
  private readonly saveVersion: HTMLButtonElement;
  private readonly versionNote: HTMLElement;
  private busy = false;

  constructor(
    private readonly doc: Document,
    private readonly ctx: DialogContext,
    private readonly client: Pick<PresetsClient, 'create' | 'addVersion'>,
    private readonly current: CurrentPreset,
    private readonly messages: MessageLine,
  ) {
    const { dialog, body } = dialogShell(doc, 'Save preset', 'save-dialog');
    this.dialog = dialog;
    this.name = h(doc, 'input', {
      type: 'text',
      name: 'name',
      required: true,
      maxlength: 120,
      autocomplete: 'off',
    });
    this.description = h(doc, 'textarea', { name: 'description', rows: 3, maxlength: 4000 });
    this.tags = h(doc, 'input', {
      type: 'text',
      name: 'tags',
      placeholder: 'comma, separated',
      autocomplete: 'off',
    });
    this.author = h(doc, 'input', {
      type: 'text',
      name: 'author',
      maxlength: 120,
      autocomplete: 'name',
    });
    this.saveNew = button(doc, 'Save as new preset', () => void this.save('new'));
    this.saveVersion = button(doc, 'Save as new version', () => void this.save('version'));
    this.versionNote = h(doc, 'p', { class: 'jf-hint' });
    append(
      body,
      labelled(doc, 'Name', this.name),
      labelled(doc, 'Description', this.description),
      labelled(doc, 'Tags', this.tags),
      labelled(doc, 'Author', this.author),
      this.versionNote,
      h(doc, 'div', { class: 'jf-actions' }, this.saveVersion, this.saveNew),
    );
  }

  open(): void {
    const ref = this.current.get();
    const scene = this.ctx.getScene();
    this.name.value = ref?.name ?? scene.name ?? '';
    this.description.value = ref?.description ?? scene.description ?? '';
    this.tags.value = (ref?.tags ?? []).join(', ');
    if (ref) this.author.value = ref.author;
    this.saveVersion.disabled = ref === null;
    this.versionNote.textContent = ref
      ? `This scene is version ${ref.version} of "${ref.name}": "Save as new version" keeps ` +
        `every ` +
        `earlier version.`
      : 'This scene is not in the library yet.';
    openDialog(this.dialog);
    this.name.focus();
  }

  private async save(mode: 'new' | 'version'): Promise<void> {
    if (this.busy) return;
    const ref = this.current.get();
    const name = this.name.value.trim();
    if (mode === 'new' && name === '') {
      this.messages.show('A preset needs a name', 'error');
      this.name.focus();
      return;
    }
    if (mode === 'version' && ref === null) return;
    this.busy = true;
    try {
      const scene = this.ctx.getScene();
      const thumbnail = await shrinkThumbnail(
        this.doc,
        await this.ctx.captureThumbnail().catch(() => null),
      );
      const saved =
        mode === 'version' && ref !== null
          ? await this.client.addVersion(ref.id, scene, thumbnail)
          : await this.client.create({
              name,
              description: this.description.value,
              author: this.author.value.trim(),
              tags: parseTags(this.tags.value),
              scene,
              thumbnail,
            });
      this.current.set(presetRef(saved));
      this.ctx.setReadOnlyUntilEdited?.(null);
      this.messages.show(
        `Saved "${saved.name}" version ${saved.version.version} (${saved.shareUrl})`,
      );
      closeDialog(this.dialog);
    } catch (error) {
      this.messages.error('Save failed', error);
    } finally {
      this.busy = false;
    }
  }
}
