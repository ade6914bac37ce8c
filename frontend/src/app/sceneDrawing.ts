/**
 * Keeps the viewport's picture of the document current: its dimension and box, the particles,
 * elements and selection, the curve being drawn, the 3D gizmo on the one selected particle, and
 * the particles the elements generated (from the last solve) with their frames on demand.
 */
import type { EditorDocument, JetfieldScene, Particle } from '../model/document';
import type { Frame } from '../view/frames';
import { generatorFrames } from '../view/frames';
import type { ViewContent } from '../view/viewport';

/** The viewport calls the drawing makes (view/viewport.ts Viewport). */
export interface DrawingTarget {
  setDimension(dim: 2 | 3, bounds: JetfieldScene['bounds']): void;
  setBounds(bounds: JetfieldScene['bounds']): void;
  setContent(content: ViewContent): void;
  setGizmo(position: readonly number[] | null): void;
  setFrames(frames: readonly Frame[], lengths: readonly number[]): void;
}

/** The pointer tools' part: the curve being drawn, and the generated particles they pick. */
export interface DrawingTools {
  readonly draft: readonly (readonly number[])[];
  setGenerated(items: { position: readonly number[]; elementKey: string }[]): void;
}

const sameBounds = (a: JetfieldScene['bounds'], b: JetfieldScene['bounds']) =>
  JSON.stringify(a) === JSON.stringify(b);

/** The indices of `keys` that are `selected`. */
const indexSet = (keys: readonly string[], selected: readonly string[]) =>
  new Set(keys.flatMap((k, i) => (selected.includes(k) ? [i] : [])));

export class SceneDrawing {
  private generated: Particle[] = [];
  private showFrames = false;
  private shownDim: 2 | 3;
  private shownBounds: JetfieldScene['bounds'];

  constructor(
    private readonly doc: EditorDocument,
    private readonly view: DrawingTarget,
    private readonly tools: DrawingTools,
  ) {
    this.shownDim = doc.scene.dim;
    this.shownBounds = doc.scene.bounds;
    view.setDimension(doc.scene.dim, doc.scene.bounds);
    doc.events.on('changed', ({ scene }) => {
      this.follow(scene);
      this.redraw();
    });
    doc.events.on('selectionChanged', () => this.redraw());
  }

  /** Draw the document, the selection and the draft again (after any of them changed). */
  redraw(): void {
    const { state, selection } = this.doc;
    this.view.setContent({
      particles: state.scene.particles,
      selectedParticles: indexSet(state.particleKeys, selection.particles),
      generated: this.generated,
      elements: state.scene.elements,
      selectedElements: indexSet(state.elementKeys, selection.elements),
      draft: this.tools.draft,
    });
    const one = selection.particles.length === 1 ? selection.particles[0] : null;
    const gizmoAt =
      one && state.particleKeys.includes(one) ? this.doc.particle(one).position : null;
    this.view.setGizmo(gizmoAt);
  }

  /**
   * The solved particles, of which those an element generated are drawn, picked (a click selects
   * their element) and framed; drawn at the next redraw.
   */
  setGenerated(particles: readonly Particle[]): void {
    this.generated = particles.filter((p) => p.element !== undefined);
    const { elements } = this.doc.scene;
    const keyOfId = new Map(elements.map((e, i) => [e.id, this.doc.state.elementKeys[i]]));
    this.tools.setGenerated(
      this.generated.flatMap((p) => {
        const elementKey = keyOfId.get(p.element!);
        return elementKey === undefined ? [] : [{ position: p.position, elementKey }];
      }),
    );
    this.drawFrames();
  }

  /** Show or hide the frames of the generated particles (the scene panel's "show frames"). */
  setShowFrames(show: boolean): void {
    this.showFrames = show;
    this.drawFrames();
  }

  /** A new dimension refits the camera; a new box only the bounds. */
  private follow(scene: JetfieldScene): void {
    if (scene.dim !== this.shownDim) {
      this.shownDim = scene.dim;
      this.shownBounds = scene.bounds;
      this.view.setDimension(scene.dim, scene.bounds);
    } else if (!sameBounds(scene.bounds, this.shownBounds)) {
      this.shownBounds = scene.bounds;
      this.view.setBounds(scene.bounds);
    }
  }

  private drawFrames(): void {
    const shown = this.showFrames
      ? generatorFrames(this.doc.scene.elements, this.generated)
      : { frames: [], lengths: [] };
    this.view.setFrames(shown.frames, shown.lengths);
  }
}
