/**
 * The 3D move gizmo's drag of the one selected particle: its start, moves and end (from the
 * viewport) make one ParticleDrag, so the whole drag is one undo step. The particle stays inside
 * the box (`onHint` says so once per drag).
 */
import type { EditorDocument } from '../model/document';
import { ParticleDrag } from '../model/drag';
import type { History } from '../model/history';
import { CLAMP_HINT, clamped, clampPoint } from './boxClamp';

/** A phase of a gizmo drag and where the gizmo is (world coordinates). */
export interface GizmoEvent {
  readonly phase: 'start' | 'move' | 'end';
  readonly position: [number, number, number];
}

export class GizmoDrag {
  private drag: ParticleDrag | null = null;
  private met = false;

  constructor(
    private readonly doc: EditorDocument,
    private readonly history: History,
    private readonly onHint: (message: string) => void = () => undefined,
  ) {}

  handle({ phase, position }: GizmoEvent): void {
    const { particles } = this.doc.selection;
    const key = particles.length === 1 ? particles[0] : null;
    if (phase === 'start' && key) {
      this.drag = ParticleDrag.begin(this.doc, [key]);
      this.met = false;
    } else if (phase === 'move' && this.drag) {
      const kept = clampPoint(position, this.doc.scene.bounds);
      if (clamped(position, kept) && !this.met) {
        this.met = true;
        this.onHint(CLAMP_HINT);
      }
      this.drag.moveTo([kept]);
    }
    else if (phase === 'end' && this.drag) {
      this.drag.end(this.history); // pushes nothing if the particle went away meanwhile (drag.ts)
      this.drag = null;
    }
  }
}
