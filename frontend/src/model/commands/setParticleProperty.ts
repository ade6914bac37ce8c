import type { DocState, EditorDocument } from '../document';
import type { Command } from '../history';
import { applyParticleChange, type ParticleChange } from '../particles';
import { checkKeyList, DocCommand, indexOfKey } from './docCommand';
import { structuredClone } from '../host';

export type SetParticlePropertyJSON = {
  type: 'setParticleProperty';
  keys: string[];
  change: ParticleChange;
};

/**
 * Set one property (order, sigma, mode, position, momentum, mu, targetVelocity, targetGradient)
 * on one or more particles. Order and mode changes add the fields the new kind needs (zeros) and
 * drop the others (see particles.applyParticleChange). Consecutive edits of the same field of
 * the same particles merge into one undo step (slider drags).
 */
export class SetParticlePropertyCommand extends DocCommand {
  static readonly TYPE = 'setParticleProperty';
  readonly type = SetParticlePropertyCommand.TYPE;
  readonly keys: readonly string[];
  private changeValue: ParticleChange;

  constructor(doc: EditorDocument, keys: readonly string[], change: ParticleChange) {
    super(doc);
    this.keys = checkKeyList(keys, 'keys');
    // fail now, not at execute: check the change against the current particles
    for (const key of this.keys) applyParticleChange(doc.particle(key), doc.scene.dim, change);
    this.changeValue = structuredClone(change);
  }

  get change(): ParticleChange {
    return this.changeValue;
  }

  get mergeKey(): string {
    return `${this.type}:${this.changeValue.field}:${this.keys.join(',')}`;
  }

  absorb(next: Command): void {
    if (!(next instanceof SetParticlePropertyCommand) || next.mergeKey !== this.mergeKey) {
      throw new RangeError(`${this.type}: cannot absorb ${next.type}`);
    }
    this.changeValue = structuredClone(next.changeValue);
  }

  protected next(state: DocState): DocState {
    const particles = state.scene.particles.slice();
    for (const key of this.keys) {
      const index = indexOfKey(state.particleKeys, key, 'particle');
      particles[index] = applyParticleChange(particles[index], state.scene.dim, this.changeValue);
    }
    return { ...state, scene: { ...state.scene, particles } };
  }

  toJSON(): SetParticlePropertyJSON {
    return {
      type: 'setParticleProperty',
      keys: [...this.keys],
      change: structuredClone(this.changeValue),
    };
  }

  static fromJSON(doc: EditorDocument, json: SetParticlePropertyJSON): SetParticlePropertyCommand {
    return new SetParticlePropertyCommand(doc, json.keys, json.change);
  }
}
