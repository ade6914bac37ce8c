import { Emitter } from './emitter';
import type { SceneDocument } from './scene';

export interface SceneModelEvents {
  /** The document changed; `revision` increases by one on every change. */
  changed: { scene: SceneDocument; revision: number };
}

/**
 * Holds the current scene document. Only commands call `replace`; views read and listen.
 */
export class SceneModel {
  readonly events = new Emitter<SceneModelEvents>();
  private current: SceneDocument;
  private rev = 0;

  constructor(scene: SceneDocument) {
    this.current = scene;
  }

  get scene(): SceneDocument {
    return this.current;
  }

  get revision(): number {
    return this.rev;
  }

  replace(scene: SceneDocument): void {
    this.current = scene;
    this.rev += 1;
    this.events.emit('changed', { scene, revision: this.rev });
  }
}
