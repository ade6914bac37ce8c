/**
 * Scene documents in and out of the editor as files (`.jetfield.json`) and links: the checks run
 * on every load (schemaVersion first, then the schema and the semantic checks, reporting the first
 * error's JSON pointer) and the file text written on export.
 */
import type { JetfieldScene } from '../../model/generated/scene';
import { SCHEMA_VERSION } from '../../model/document';
import { checkScene } from '../../model/sceneSemantics';
import { formatSceneErrors } from '../../model/validateScene';

export const SCENE_FILE_EXTENSION = '.jetfield.json';
/**
 * Largest file the import reads (the server's default preset size limit,
 * JETFIELD_MAX_PRESET_BYTES).
 */
export const MAX_SCENE_FILE_BYTES = 16_000_000;

export type SceneCheck =
  | { readonly ok: true; readonly scene: JetfieldScene }
  | { readonly ok: false; readonly message: string };

/**
 * Metadata of a library preset, kept in the file (`name`, `description`, `meta.author`,
 * `meta.tags`).
 */
export interface FileMetadata {
  readonly name?: string;
  readonly description?: string;
  readonly author?: string;
  readonly tags?: readonly string[];
}

/**
 * Check a parsed document: a `schemaVersion` newer than this editor knows is refused with a message
 * saying so; otherwise the first schema or semantic error is reported with its path.
 */
export function checkSceneDocument(value: unknown): SceneCheck {
  if (typeof value !== 'object' || value === null || Array.isArray(value)) {
    return { ok: false, message: 'not a scene document: expected a JSON object at (document)' };
  }
  const version = (value as { schemaVersion?: unknown }).schemaVersion;
  if (typeof version === 'number' && Number.isInteger(version) && version > SCHEMA_VERSION) {
    return {
      ok: false,
      message: `schemaVersion ${version} is newer than this Jetfield supports (${SCHEMA_VERSION})`,
    };
  }
  const result = checkScene(value);
  return result.ok
    ? { ok: true, scene: result.scene }
    : { ok: false, message: formatSceneErrors(result.errors) };
}

/** Parse and check the text of an imported file; the message names the file and the first error. */
export function parseSceneFile(text: string, fileName: string): SceneCheck {
  let value: unknown;
  try {
    value = JSON.parse(text);
  } catch (error) {
    return {
      ok: false,
      message: `${fileName} was not opened: it is not JSON (${(error as Error).message})`,
    };
  }
  const result = checkSceneDocument(value);
  return result.ok
    ? result
    : { ok: false, message: `${fileName} was not opened: ${result.message}` };
}

/** Read and check a File (size-limited); nothing is loaded here, the caller decides. */
export async function readSceneFile(file: Blob & { readonly name: string }): Promise<SceneCheck> {
  if (file.size > MAX_SCENE_FILE_BYTES) {
    return {
      ok: false,
      message:
        `${file.name} was not opened: it is ${file.size} bytes, the limit is ` +
        `${MAX_SCENE_FILE_BYTES}`,
    };
  }
  return parseSceneFile(await blobText(file), file.name);
}

/** A Blob's text as UTF-8 (Blob.text where it exists, FileReader elsewhere). */
function blobText(blob: Blob): Promise<string> {
  if (typeof blob.text === 'function') return blob.text();
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(String(reader.result));
    reader.onerror = () => reject(reader.error ?? new Error('cannot read the file'));
    reader.readAsText(blob);
  });
}

/**
 * The scene with the preset's metadata folded in (name, description, meta.author and meta.tags).
 */
export function sceneWithMetadata(
  scene: JetfieldScene,
  metadata: FileMetadata = {},
): JetfieldScene {
  const out: JetfieldScene = { ...scene };
  if (metadata.name) out.name = metadata.name;
  if (metadata.description) out.description = metadata.description;
  if (metadata.author || (metadata.tags && metadata.tags.length > 0)) {
    const meta: Record<string, unknown> = { ...(scene.meta ?? {}) };
    if (metadata.author) meta.author = metadata.author;
    if (metadata.tags && metadata.tags.length > 0) meta.tags = [...metadata.tags];
    out.meta = meta;
  }
  return out;
}

/** The file's text: the scene document, indented, with a final newline. */
export function sceneFileText(scene: JetfieldScene): string {
  return `${JSON.stringify(scene, null, 2)}\n`;
}

/**
 * "Tornado for shot 12" -> "Tornado-for-shot-12.jetfield.json" (ASCII letters, digits, - and _).
 */
export function sceneFileName(name: string | undefined): string {
  const slug = (name ?? '')
    .replace(/[^A-Za-z0-9_-]+/g, '-')
    .replace(/^-+|-+$/g, '')
    .slice(0, 60);
  return `${slug || 'scene'}${SCENE_FILE_EXTENSION}`;
}
