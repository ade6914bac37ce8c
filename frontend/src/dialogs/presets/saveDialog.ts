/**
 * Save the open scene to the library: a new preset (name, description, tags, author, thumbnail
 * from the canvas, published to the team library or not) or, when the scene came from a library
 * preset, its next version. A preset this browser holds no edit token for (opened from a share
 * link) is never overwritten: "save as new version" then copies the version that was opened into
 * a new preset of this browser and saves the scene as the copy's next version.
 */
import type { DialogContext } from '../context';
import { type CurrentPreset, type PresetRef, presetRef } from '../currentPreset';
import { append, button, h, labelled } from '../../view/dom';
import { closeDialog, dialogShell, openDialog } from '../shell';
import type { MessageLine } from '../messageLine';
import type { Preset, PresetsClient } from '../../api/presetsClient';
import type { JetfieldScene } from '../../model/generated/scene';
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
  private readonly publish: HTMLInputElement;
  private readonly saveNew: HTMLButtonElement;
  private readonly saveVersion: HTMLButtonElement;
  private readonly versionNote: HTMLElement;
  private busy = false;

  constructor(
    private readonly doc: Document,
    private readonly ctx: DialogContext,
    private readonly client: Pick<
      PresetsClient,
      'create' | 'addVersion' | 'update' | 'duplicate' | 'canEdit'
    >,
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
    this.publish = h(doc, 'input', { type: 'checkbox', name: 'published' });
    this.saveNew = button(doc, 'Save as new preset', () => void this.save('new'));
    this.saveVersion = button(doc, 'Save as new version', () => void this.save('version'));
    this.versionNote = h(doc, 'p', { class: 'jf-hint' });
    append(
      body,
      labelled(doc, 'Name', this.name),
      labelled(doc, 'Description', this.description),
      labelled(doc, 'Tags', this.tags),
      labelled(doc, 'Author', this.author),
      labelled(doc, 'Publish to the team library (new presets)', this.publish),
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
    const mine = ref !== null && this.client.canEdit(ref.id);
    this.saveVersion.textContent =
      ref === null || mine ? 'Save as new version' : 'Save as new version of a copy';
    this.versionNote.textContent =
      ref === null
        ? 'This scene is not in the library yet.'
        : mine
          ? `This scene is version ${ref.version} of "${ref.name}": "Save as new version" keeps ` +
            'every earlier version.'
          : `This scene is version ${ref.version} of "${ref.name}", shared with you: this ` +
            'browser cannot change it. "Save as new version of a copy" copies that version ' +
            'into a new preset of yours and saves this scene as its next version.';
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
          ? await this.saveVersionOf(ref, name, scene, thumbnail)
          : await this.client.create({
              name,
              description: this.description.value,
              author: this.author.value.trim(),
              tags: parseTags(this.tags.value),
              scene,
              thumbnail,
              published: this.publish.checked,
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

  /**
   * A new version of `ref` (or of this browser's copy of it), then the name, description and
   * tags the user edited in the form (they differ from `ref`'s) where the saved preset lacks
   * them: a version holds only the scene, so without the PATCH those edits would be lost
   * without a word. A copy's server-given name stays unless the name was edited.
   */
  private async saveVersionOf(
    ref: PresetRef,
    name: string,
    scene: JetfieldScene,
    thumbnail: string | null,
  ): Promise<Preset> {
    const saved = await this.client.addVersion(await this.writableId(ref, name), scene, thumbnail);
    const description = this.description.value;
    const tags = parseTags(this.tags.value);
    const same = (a: readonly string[], b: readonly string[]) => a.join('\n') === b.join('\n');
    const edited = {
      name: name !== '' && name !== ref.name && name !== saved.name,
      description: description !== ref.description && description !== saved.description,
      tags: !same(tags, ref.tags) && !same(tags, saved.tags),
    };
    const patch = {
      ...(edited.name ? { name } : {}),
      ...(edited.description ? { description } : {}),
      ...(edited.tags ? { tags } : {}),
    };
    if (Object.keys(patch).length === 0) return saved;
    try {
      return { ...saved, ...(await this.client.update(saved.id, patch)) };
    } catch (error) {
      throw new Error(
        `version ${saved.version.version} was saved, but not the new name, description or ` +
          `tags: ${error instanceof Error ? error.message : String(error)}`,
        { cause: error },
      );
    }
  }

  /**
   * The preset a new version goes to: `ref` itself when this browser may change it, else a copy
   * of the version that was opened (named from the form, or the server's "<name> (copy)").
   */
  private async writableId(ref: PresetRef, name: string): Promise<string> {
    if (this.client.canEdit(ref.id)) return ref.id;
    const author = this.author.value.trim();
    const copy = await this.client.duplicate(ref.id, {
      version: ref.version,
      ...(name !== '' && name !== ref.name ? { name } : {}),
      ...(author !== '' ? { author } : {}),
    });
    return copy.id;
  }
}
