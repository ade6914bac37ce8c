/**
 * Scene files: export the open scene (with its preset's metadata) as `.jetfield.json`, import one
 * (or a `.jetz` particle file, read by the server as free particles) by file picker or by dropping
 * it anywhere on the page. A refused file changes nothing.
 */
import { ApiError } from '../../api/errors';
import { isJetzFile, JetzClient } from '../../api/jetzClient';
import type { DialogContext } from '../context';
import type { CurrentPreset } from '../currentPreset';
import { downloadBlob } from '../../view/download';
import { h } from '../../view/dom';
import {
  checkSceneDocument,
  readSceneFile,
  type SceneCheck,
  sceneFileName,
  sceneFileText,
  sceneWithMetadata,
} from './sceneFile';
import type { SceneLoader } from '../sceneLoader';

export class FileTransfer {
  /** The hidden `<input type=file>` behind "Import". */
  readonly input: HTMLInputElement;
  private readonly stopDrop: () => void;

  constructor(
    private readonly doc: Document,
    private readonly ctx: DialogContext,
    private readonly current: CurrentPreset,
    private readonly loader: SceneLoader,
    dropTarget: HTMLElement,
    private readonly jetz: JetzClient = new JetzClient(),
  ) {
    this.input = h(doc, 'input', {
      type: 'file',
      accept: '.json,application/json,.jetz',
      hidden: true,
      'data-testid': 'import-file',
    });
    this.input.addEventListener('change', () => {
      const file = this.input.files?.[0];
      this.input.value = '';
      if (file) void this.importFile(file);
    });
    this.stopDrop = this.listenForDrops(dropTarget);
  }

  /** Open the file picker. */
  pick(): void {
    this.input.click();
  }

  /**
   * Check the file and load it; on refusal the open scene is untouched and the message names the
   * first error.
   */
  async importFile(file: File): Promise<boolean> {
    let checked: SceneCheck;
    try {
      checked = isJetzFile(file.name) ? await this.readJetz(file) : await readSceneFile(file);
    } catch (error) {
      this.loader.refuse(
        `${file.name} was not opened: cannot read it (${(error as Error).message})`,
      );
      return false;
    }
    if (!checked.ok) {
      this.loader.refuse(checked.message);
      return false;
    }
    return this.loader.openScene(checked.scene, `Import ${file.name}`, `file ${file.name}`);
  }

  /** The scene the server reads from a .jetz file, checked by the editor like any document. */
  private async readJetz(file: File): Promise<SceneCheck> {
    let document: unknown;
    try {
      document = await this.jetz.sceneOf(file, file.name);
    } catch (error) {
      if (!(error instanceof ApiError)) throw error;
      return { ok: false, message: `${file.name} was not opened: ${error.describe()}` };
    }
    const checked = checkSceneDocument(document);
    return checked.ok
      ? checked
      : { ok: false, message: `${file.name} was not opened: ${checked.message}` };
  }

  /** Download the open scene as `<name>.jetfield.json`. */
  exportFile(): void {
    const ref = this.current.get();
    const scene = sceneWithMetadata(this.ctx.getScene(), ref ?? {});
    const blob = new Blob([sceneFileText(scene)], { type: 'application/json' });
    downloadBlob(this.doc, blob, sceneFileName(ref?.name ?? scene.name));
  }

  dispose(): void {
    this.stopDrop();
    this.input.remove();
  }

  private listenForDrops(target: HTMLElement): () => void {
    const hasFiles = (event: DragEvent) =>
      Array.from(event.dataTransfer?.types ?? []).includes('Files');
    const over = (event: DragEvent) => {
      if (!hasFiles(event)) return;
      event.preventDefault();
      if (event.dataTransfer) event.dataTransfer.dropEffect = 'copy';
      target.dataset.dropping = 'true';
    };
    const leave = () => delete target.dataset.dropping;
    const drop = (event: DragEvent) => {
      if (!hasFiles(event)) return;
      event.preventDefault();
      delete target.dataset.dropping;
      const file = event.dataTransfer?.files[0];
      if (file) void this.importFile(file);
    };
    target.addEventListener('dragover', over);
    target.addEventListener('dragleave', leave);
    target.addEventListener('drop', drop);
    return () => {
      target.removeEventListener('dragover', over);
      target.removeEventListener('dragleave', leave);
      target.removeEventListener('drop', drop);
    };
  }
}
