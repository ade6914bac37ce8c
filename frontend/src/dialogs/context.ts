/** The contract between the editor (frontend/src/main.ts) and the dialogs. */
import type { JetfieldScene } from '../model/generated/scene';
import type { FrameExportSource } from './frame/frameExport';

export interface DialogContext {
  /** The current scene document. */
  getScene(): JetfieldScene;
  /** Load a scene as ONE undoable command (ReplaceSceneCommand) and keep it. */
  replaceScene(scene: JetfieldScene, label: string): void;
  /** Mark the scene as an opened shared version (read-only until edited), or clear the mark. */
  setReadOnlyUntilEdited?(info: { presetId: string; version: number } | null): void;
  /** Status line / toast, shown as text (never innerHTML). */
  notify(message: string, kind?: 'info' | 'error'): void;
  /** PNG data URL of the current canvas, or null. */
  captureThumbnail(): Promise<string | null>;
  /** The loaded frame backdrop: the Export dialog offers it deformed (dialogs/frame/). */
  readonly frameExport?: FrameExportSource;
  /** The Motion panel's blend b, which a dynamics sequence export moves the particles with. */
  dynamicsBlend?(): number;
}
