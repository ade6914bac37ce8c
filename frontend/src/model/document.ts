/**
 * The editor's document: the scene (shared/schema, generated types) plus stable editor keys for
 * its particles and elements, and the selection (which is not part of the document and never
 * enters the history). Only commands change the state (`apply`); views read and listen.
 */
import { Emitter } from './emitter';
import type { Element, JetfieldScene, Particle } from './generated/scene';

export type { Element, JetfieldScene, Particle } from './generated/scene';

/** The scene with a key per particle and per element (parallel to the scene's arrays). */
export interface DocState {
  readonly scene: JetfieldScene;
  readonly particleKeys: readonly string[];
  readonly elementKeys: readonly string[];
}

export interface Selection {
  readonly particles: readonly string[];
  readonly elements: readonly string[];
}

export interface DocumentEvents {
  /**
   * The state changed; `revision` increases by one on every change. `reason` is the command type,
   * "preview"/"cancel" (model/drag.ts), "gestureEnd" (endGesture) or "reset". `gestureStep`: one
   * step of a gesture in progress (a drag preview, a slider being dragged), more are coming; its
   * last step is not one.
   */
  changed: {
    state: DocState;
    scene: JetfieldScene;
    revision: number;
    reason: string;
    gestureStep: boolean;
  };
  selectionChanged: Selection;
}

/** The newest scene format version this editor reads and writes (shared/schema). */
export const SCHEMA_VERSION = 1;

/** An empty scene of dimension `dim` (the "new scene" of the editor; a = 1, divergence-free). */
export function emptyScene(dim: 2 | 3, bounds?: JetfieldScene['bounds']): JetfieldScene {
  if (dim !== 2 && dim !== 3) throw new RangeError(`dim must be 2 or 3, got ${dim}`);
  const box =
    bounds ?? (dim === 2 ? { min: [-3, -3], max: [3, 3] } : { min: [-3, -3, -3], max: [3, 3, 3] });
  if (
    box.min.length !== dim ||
    box.max.length !== dim ||
    !box.min.every((lo, i) => lo < box.max[i])
  ) {
    throw new RangeError(`bounds must be ${dim}D with min < max, got ${JSON.stringify(box)}`);
  }
  return {
    schemaVersion: SCHEMA_VERSION,
    dim,
    kernel: { a: 1 },
    bounds: { min: [...box.min], max: [...box.max] } as JetfieldScene['bounds'],
    particles: [],
    elements: [],
  };
}

const EMPTY_SELECTION: Selection = { particles: [], elements: [] };

function checkKeys(state: DocState): void {
  const { scene, particleKeys, elementKeys } = state;
  if (particleKeys.length !== scene.particles.length) {
    throw new RangeError(
      `particleKeys must have ${scene.particles.length} entries, got ${particleKeys.length}`,
    );
  }
  if (elementKeys.length !== scene.elements.length) {
    throw new RangeError(
      `elementKeys must have ${scene.elements.length} entries, got ${elementKeys.length}`,
    );
  }
  const all = [...particleKeys, ...elementKeys];
  if (new Set(all).size !== all.length)
    throw new RangeError(`keys must be unique, got ${JSON.stringify(all)}`);
}

/** The change reason of a drag step (model/drag.ts): a gesture step, more are coming. */
export const PREVIEW_REASON = 'preview';
/** The reason of endGesture's change: the gesture ended without changing anything more. */
const GESTURE_END_REASON = 'gestureEnd';

export class EditorDocument {
  readonly events = new Emitter<DocumentEvents>();
  private current: DocState;
  private rev = 0;
  private counter = 0;
  /** Depth of asGestureStep calls in progress. */
  private gestureSteps = 0;
  /** Whether the last change was a gesture step (its gesture has not ended with a change yet). */
  private inGesture = false;
  private selected: Selection = EMPTY_SELECTION;

  constructor(scene: JetfieldScene) {
    this.current = this.keyed(scene);
  }

  get state(): DocState {
    return this.current;
  }

  get scene(): JetfieldScene {
    return this.current.scene;
  }

  get revision(): number {
    return this.rev;
  }

  get selection(): Selection {
    return this.selected;
  }

  /** A key never handed out before by this document (`p7`, `e8`). */
  newKey(prefix: 'p' | 'e'): string {
    this.counter += 1;
    return `${prefix}${this.counter}`;
  }

  /** Make sure `newKey` never returns `key` (for keys read back from JSON). */
  reserveKey(key: string): void {
    const n = Number(/^[pe](\d+)$/.exec(key)?.[1]);
    if (Number.isInteger(n) && n > this.counter) this.counter = n;
  }

  /** The same scene with fresh keys for every particle and element. */
  keyed(scene: JetfieldScene): DocState {
    return {
      scene,
      particleKeys: scene.particles.map(() => this.newKey('p')),
      elementKeys: scene.elements.map(() => this.newKey('e')),
    };
  }

  particleIndex(key: string): number {
    const index = this.current.particleKeys.indexOf(key);
    if (index < 0) throw new RangeError(`no particle with key ${JSON.stringify(key)}`);
    return index;
  }

  elementIndex(key: string): number {
    const index = this.current.elementKeys.indexOf(key);
    if (index < 0) throw new RangeError(`no element with key ${JSON.stringify(key)}`);
    return index;
  }

  particle(key: string): Particle {
    return this.current.scene.particles[this.particleIndex(key)];
  }

  element(key: string): Element {
    return this.current.scene.elements[this.elementIndex(key)];
  }

  /**
   * Run `change` (commands executed in it) as a step of a gesture in progress: a panel's slider
   * while it is dragged. Listeners see `gestureStep` on its changes (the live session holds its
   * full pass back for the next step).
   */
  asGestureStep(change: () => void): void {
    this.gestureSteps += 1;
    try {
      change();
    } finally {
      this.gestureSteps -= 1;
    }
  }

  /** Whether the last change was a step of a gesture that has not ended yet. */
  get gestureInProgress(): boolean {
    return this.inGesture;
  }

  /**
   * A gesture ended (pointer or slider released). Its last change is usually an ordinary one (the
   * drag's command); when the release changed nothing more (a slider let go on its last value, a
   * drag back to its start), the state is announced once more as an ordinary change, so listeners
   * do not wait for steps that will not come.
   */
  endGesture(): void {
    if (this.inGesture) this.apply(this.current, GESTURE_END_REASON);
  }

  /** Replace the state (commands and drags only). Prunes the selection of keys that are gone. */
  apply(state: DocState, reason: string): void {
    checkKeys(state);
    for (const key of [...state.particleKeys, ...state.elementKeys]) this.reserveKey(key);
    this.current = state;
    this.rev += 1;
    const gestureStep = reason === PREVIEW_REASON || this.gestureSteps > 0;
    this.inGesture = gestureStep;
    this.events.emit('changed', {
      state,
      scene: state.scene,
      revision: this.rev,
      reason,
      gestureStep,
    });
    const particles = this.selected.particles.filter((k) => state.particleKeys.includes(k));
    const elements = this.selected.elements.filter((k) => state.elementKeys.includes(k));
    if (
      particles.length !== this.selected.particles.length ||
      elements.length !== this.selected.elements.length
    ) {
      this.select({ particles, elements });
    }
  }

  /**
   * Start over from `scene` with fresh keys, outside the history (loading, restoring an autosave).
   */
  reset(scene: JetfieldScene): void {
    this.selected = EMPTY_SELECTION;
    this.apply(this.keyed(scene), 'reset');
    this.events.emit('selectionChanged', this.selected);
  }

  /** Set the selection; unknown keys are refused. */
  select(selection: Partial<Selection>): void {
    const particles = [...new Set(selection.particles ?? [])];
    const elements = [...new Set(selection.elements ?? [])];
    for (const k of particles) this.particleIndex(k);
    for (const k of elements) this.elementIndex(k);
    this.selected = { particles, elements };
    this.events.emit('selectionChanged', this.selected);
  }

  /** Add to the selection, or remove what is already selected (shift-click). */
  toggleSelection(selection: Partial<Selection>): void {
    const flip = (have: readonly string[], keys: readonly string[] = []) => {
      const out = have.filter((k) => !keys.includes(k));
      return [...out, ...keys.filter((k) => !have.includes(k))];
    };
    this.select({
      particles: flip(this.selected.particles, selection.particles),
      elements: flip(this.selected.elements, selection.elements),
    });
  }

  clearSelection(): void {
    this.select(EMPTY_SELECTION);
  }
}
