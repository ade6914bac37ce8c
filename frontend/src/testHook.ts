import type { StreamlinesResult } from './api/types';
import type { SceneDocument } from './model/scene';

/** Read-only probes for the browser tests (window.__jetfield). */
export interface JetfieldTestHook {
  readonly scene: SceneDocument;
  readonly revision: number;
  readonly lastResult: StreamlinesResult | null;
  /** Client (page) coordinates of a world point, for clicking at exact positions. */
  worldToClient(x: number, y: number): [number, number];
}

declare global {
  interface Window {
    __jetfield?: JetfieldTestHook;
  }
}

export function installTestHook(hook: JetfieldTestHook): void {
  window.__jetfield = hook;
}
