/**
 * Every way a scene enters the editor from the dialogs (gallery, library, share link, scene link,
 * file) goes through here: the document is checked first and only a valid one replaces the open
 * scene (one undoable command), so a refused load loses nothing.
 */
import type { DialogContext } from './context';
import { type CurrentPreset, presetRef } from './currentPreset';
import type { MessageLine } from './messageLine';
import type { Preset } from '../api/presetsClient';
import { checkSceneDocument } from './files/sceneFile';

export class SceneLoader {
  constructor(
    private readonly ctx: DialogContext,
    private readonly current: CurrentPreset,
    private readonly messages: MessageLine,
  ) {}

  /**
   * Open a library preset's version; `readOnly` marks it read-only until edited (share links).
   * Returns whether it was loaded.
   */
  openPreset(preset: Preset, readOnly: boolean): boolean {
    const checked = checkSceneDocument(preset.version.scene);
    const what = `"${preset.name}" version ${preset.version.version}`;
    if (!checked.ok) {
      this.messages.show(`Preset ${what} was not opened: ${checked.message}`, 'error');
      return false;
    }
    this.ctx.replaceScene(checked.scene, `Open preset ${what}`);
    this.current.set(presetRef(preset));
    this.ctx.setReadOnlyUntilEdited?.(
      readOnly ? { presetId: preset.id, version: preset.version.version } : null,
    );
    const migrated =
      preset.version.migratedFrom === null
        ? ''
        : ` (migrated from schemaVersion ${preset.version.migratedFrom})`;
    const mode = readOnly ? ', read-only until you edit it' : '';
    this.messages.show(`Opened preset ${what}${migrated}${mode}`);
    return true;
  }

  /**
   * Open a scene that is not a library preset (gallery, file, link). `source` names it in messages.
   */
  openScene(value: unknown, label: string, source: string): boolean {
    const checked = checkSceneDocument(value);
    if (!checked.ok) {
      this.messages.show(`${source} was not opened: ${checked.message}`, 'error');
      return false;
    }
    this.ctx.replaceScene(checked.scene, label);
    this.current.set(null);
    this.ctx.setReadOnlyUntilEdited?.(null);
    this.messages.show(`Opened ${source}`);
    return true;
  }

  /** Report a refusal that happened before there was a document (unreadable file, damaged link). */
  refuse(message: string): void {
    this.messages.show(message, 'error');
  }
}
