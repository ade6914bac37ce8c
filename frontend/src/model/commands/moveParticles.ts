import type { DocState, EditorDocument, Particle } from '../document';
import { checkVector, type Vec } from '../particles';
import { checkKeyList, DocCommand, indexOfKey } from './docCommand';

export type MoveParticlesJSON = {
  type: 'moveParticles';
  keys: string[];
  from: Vec[];
  to: Vec[];
};

/**
 * Move several particles from `from` to `to` (one position per key). A drag is one such command:
 * `from` is taken at pointer-down, `to` at pointer-up (see ParticleDrag). Undo restores `from`
 * exactly, whatever previews happened in between.
 */
export class MoveParticlesCommand extends DocCommand {
  static readonly TYPE = 'moveParticles';
  readonly type = MoveParticlesCommand.TYPE;
  readonly keys: readonly string[];
  readonly from: readonly Vec[];
  readonly to: readonly Vec[];

  constructor(
    doc: EditorDocument,
    keys: readonly string[],
    from: readonly Vec[],
    to: readonly Vec[],
  ) {
    super(doc);
    this.keys = checkKeyList(keys, 'keys');
    const dim = doc.scene.dim;
    if (from.length !== keys.length || to.length !== keys.length) {
      throw new RangeError(
        `from and to must have ${keys.length} positions, got ${from.length} and ${to.length}`,
      );
    }
    this.from = from.map((p, i) => checkVector(`from[${i}]`, p, dim));
    this.to = to.map((p, i) => checkVector(`to[${i}]`, p, dim));
  }

  protected next(state: DocState): DocState {
    return placed(state, this.keys, this.to);
  }

  /** Restore the pointer-down positions (the state before execute may have been a drag preview). */
  override undo(): void {
    this.doc.apply(placed(this.doc.state, this.keys, this.from), this.type);
  }

  toJSON(): MoveParticlesJSON {
    return {
      type: 'moveParticles',
      keys: [...this.keys],
      from: this.from.map((p) => [...p]),
      to: this.to.map((p) => [...p]),
    };
  }

  static fromJSON(doc: EditorDocument, json: MoveParticlesJSON): MoveParticlesCommand {
    return new MoveParticlesCommand(doc, json.keys, json.from, json.to);
  }
}

/**
 * The state with each keyed particle at its position (a pure helper, also used by drag previews).
 */
export function placed(
  state: DocState,
  keys: readonly string[],
  positions: readonly Vec[],
): DocState {
  const particles = state.scene.particles.slice();
  keys.forEach((key, i) => {
    const index = indexOfKey(state.particleKeys, key, 'particle');
    particles[index] = { ...particles[index], position: [...positions[i]] as Particle['position'] };
  });
  return { ...state, scene: { ...state.scene, particles } };
}
