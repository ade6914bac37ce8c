/**
 * Drags as one undo step: positions are captured at pointer-down (`begin`), the document shows
 * previews while the pointer moves (reason "preview", outside the history), and pointer-up
 * (`end`) pushes ONE command from the captured positions to the last preview (a drag back to
 * its start pushes none and ends the gesture with `EditorDocument.endGesture`); Escape puts the
 * positions back (reason "cancel", also outside the history).
 */
import { MoveControlPointCommand, withControlPoint } from './commands/moveControlPoint';
import { MoveParticlesCommand, placed } from './commands/moveParticles';
import { type EditorDocument, PREVIEW_REASON } from './document';
import type { History } from './history';
import { checkVector, type Vec } from './particles';

/** The reason of a cancelled drag's restore: the gesture's last change. */
const CANCEL_REASON = 'cancel';

export class ParticleDrag {
  readonly keys: readonly string[];
  /** Positions at pointer-down. */
  readonly from: readonly Vec[];
  private to: Vec[];
  private open = true;

  private constructor(
    private readonly doc: EditorDocument,
    keys: readonly string[],
  ) {
    if (keys.length === 0) throw new RangeError('keys must name at least one particle');
    this.keys = [...keys];
    this.from = keys.map((k) => [...doc.particle(k).position]);
    this.to = this.from.map((p) => [...p]);
  }

  /** Pointer-down on the selection `keys`. */
  static begin(doc: EditorDocument, keys: readonly string[]): ParticleDrag {
    return new ParticleDrag(doc, keys);
  }

  get active(): boolean {
    return this.open;
  }

  /** Pointer-move: every dragged particle at its pointer-down position plus `offset`. */
  moveBy(offset: readonly number[]): void {
    const d = checkVector('offset', offset, this.doc.scene.dim);
    this.moveTo(this.from.map((p) => p.map((x, i) => x + d[i])));
  }

  /**
   * Whether a dragged particle is gone: deleted, or undone away, while the button was held (the
   * keyboard is not locked during a drag). The drag then moves nothing and pushes nothing.
   */
  get lost(): boolean {
    const alive = this.doc.state.particleKeys;
    return this.keys.some((k) => !alive.includes(k));
  }

  /** Pointer-move with explicit positions, one per key (e.g. from TransformControls). */
  moveTo(positions: readonly Vec[]): void {
    if (!this.open) throw new Error('drag already ended');
    if (positions.length !== this.keys.length)
      throw new RangeError(
        `positions must have ${this.keys.length} entries, got ${positions.length}`,
      );
    this.to = positions.map((p, i) => checkVector(`positions[${i}]`, p, this.doc.scene.dim));
    if (this.lost) return;
    this.doc.apply(placed(this.doc.state, this.keys, this.to), PREVIEW_REASON);
  }

  /** Pointer-up: push one command (null when nothing moved, or a dragged particle is gone). */
  end(history: History): MoveParticlesCommand | null {
    if (!this.open) throw new Error('drag already ended');
    this.open = false;
    const moved = this.to.some((p, i) => p.some((x, j) => x !== this.from[i][j]));
    if (!moved || this.lost) {
      this.doc.endGesture(); // back where it started (the previews' last state, now final), or gone
      return null;
    }
    const command = new MoveParticlesCommand(this.doc, this.keys, this.from, this.to);
    history.execute(command);
    return command;
  }

  /** Escape: put everything back, push nothing. */
  cancel(): void {
    if (!this.open) return;
    this.open = false;
    if (this.lost) return;
    this.doc.apply(placed(this.doc.state, this.keys, this.from), CANCEL_REASON);
  }
}

export class ControlPointDrag {
  readonly from: Vec;
  private to: Vec;
  private open = true;

  private constructor(
    private readonly doc: EditorDocument,
    readonly key: string,
    readonly index: number,
  ) {
    const element = doc.element(key);
    if (element.type !== 'curve')
      throw new RangeError(`element ${JSON.stringify(element.id)} is not a curve`);
    const point = element.controlPoints[index];
    if (point === undefined)
      throw new RangeError(`index must be in 0..${element.controlPoints.length - 1}, got ${index}`);
    this.from = [...point];
    this.to = [...point];
  }

  static begin(doc: EditorDocument, key: string, index: number): ControlPointDrag {
    return new ControlPointDrag(doc, key, index);
  }

  get active(): boolean {
    return this.open;
  }

  /** Whether the dragged point is gone (its curve deleted, or the point undone away, mid-drag). */
  get lost(): boolean {
    const i = this.doc.state.elementKeys.indexOf(this.key);
    const element = i < 0 ? undefined : this.doc.scene.elements[i];
    return element?.type !== 'curve' || element.controlPoints[this.index] === undefined;
  }

  moveTo(point: readonly number[]): void {
    if (!this.open) throw new Error('drag already ended');
    this.to = checkVector('point', point, this.doc.scene.dim);
    if (this.lost) return;
    this.doc.apply(withControlPoint(this.doc.state, this.key, this.index, this.to), PREVIEW_REASON);
  }

  end(history: History): MoveControlPointCommand | null {
    if (!this.open) throw new Error('drag already ended');
    this.open = false;
    if (this.lost || this.to.every((x, i) => x === this.from[i])) {
      this.doc.endGesture();
      return null;
    }
    const command = new MoveControlPointCommand(this.doc, this.key, this.index, this.from, this.to);
    history.execute(command);
    return command;
  }

  cancel(): void {
    if (!this.open) return;
    this.open = false;
    if (this.lost) return;
    this.doc.apply(
      withControlPoint(this.doc.state, this.key, this.index, this.from),
      CANCEL_REASON,
    );
  }
}
