/**
 * The 3D camera kept with the autosaved scene (under `jetfield.scene.camera`, beside its other
 * editor state): restored on reload when the scene is still the one it was saved with (same
 * dimension and box), so a new or different scene is framed afresh. A convenience: what cannot
 * be read or written is dropped without a word.
 */
import type { StorageLike } from '../model/autosave';
import type { JetfieldScene } from '../model/document';

export const CAMERA_KEY = 'jetfield.scene.camera';

/** Where the camera is and what it looks at (world coordinates). */
export interface CameraPose {
  readonly position: readonly [number, number, number];
  readonly target: readonly [number, number, number];
}

type SceneShape = Pick<JetfieldScene, 'dim' | 'bounds'>;

/** A pose read back from storage: two finite 3-vectors, else null. */
export function readPose(value: unknown): CameraPose | null {
  if (!value || typeof value !== 'object') return null;
  const { position, target } = value as { position?: unknown; target?: unknown };
  const vector = (v: unknown): v is [number, number, number] =>
    Array.isArray(v) && v.length === 3 && v.every((x) => typeof x === 'number' && isFinite(x));
  return vector(position) && vector(target) ? { position, target } : null;
}

export class CameraMemory {
  constructor(
    private readonly storage: StorageLike | null,
    private readonly key: string = CAMERA_KEY,
  ) {}

  /** Keep `pose` for the 3D `scene`. */
  save(scene: SceneShape, pose: CameraPose): void {
    if (scene.dim !== 3) return;
    try {
      this.storage?.setItem(this.key, JSON.stringify({ bounds: scene.bounds, pose }));
    } catch {
      // storage full or blocked: the camera just is not remembered
    }
  }

  /** The pose saved for this `scene` (3D, same box), or null. */
  recall(scene: SceneShape): CameraPose | null {
    if (scene.dim !== 3) return null;
    try {
      const text = this.storage?.getItem(this.key);
      const value = text ? (JSON.parse(text) as { bounds?: unknown; pose?: unknown }) : null;
      if (!value || JSON.stringify(value.bounds) !== JSON.stringify(scene.bounds)) return null;
      return readPose(value.pose);
    } catch {
      return null;
    }
  }
}
