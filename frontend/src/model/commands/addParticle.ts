import type { DocState, EditorDocument, Particle } from '../document';
import { checkVector } from '../particles';
import { DocCommand } from './docCommand';
import { checkItemValid } from './elementChecks';
import { structuredClone } from '../host';

export type AddParticleJSON = {
  type: 'addParticle';
  particle: Particle;
  key: string;
  index: number | null;
};

/**
 * Add one particle (at the end, or at `index`); it must be valid. Its key is chosen now so JSON
 * replays match.
 */
export class AddParticleCommand extends DocCommand {
  static readonly TYPE = 'addParticle';
  readonly type = AddParticleCommand.TYPE;
  readonly particle: Particle;
  readonly key: string;
  readonly index: number | null;

  constructor(
    doc: EditorDocument,
    particle: Particle,
    options: { key?: string; index?: number | null } = {},
  ) {
    super(doc);
    checkVector('particle.position', particle.position, doc.scene.dim);
    this.particle = structuredClone(particle);
    this.key = options.key ?? doc.newKey('p');
    doc.reserveKey(this.key);
    this.index = options.index ?? null;
    this.next(doc.state); // validate now
  }

  protected next(state: DocState): DocState {
    const at = this.index ?? state.scene.particles.length;
    if (!(Number.isInteger(at) && at >= 0 && at <= state.scene.particles.length)) {
      throw new RangeError(`index must be in 0..${state.scene.particles.length}, got ${at}`);
    }
    if (state.particleKeys.includes(this.key))
      throw new RangeError(`key ${this.key} is already in use`);
    const particles = state.scene.particles.slice();
    particles.splice(at, 0, structuredClone(this.particle));
    const particleKeys = state.particleKeys.slice();
    particleKeys.splice(at, 0, this.key);
    const scene = { ...state.scene, particles };
    checkItemValid(scene, `/particles/${at}`, 'particle');
    return { ...state, scene, particleKeys };
  }

  toJSON(): AddParticleJSON {
    return {
      type: 'addParticle',
      particle: structuredClone(this.particle),
      key: this.key,
      index: this.index,
    };
  }

  static fromJSON(doc: EditorDocument, json: AddParticleJSON): AddParticleCommand {
    return new AddParticleCommand(doc, json.particle, { key: json.key, index: json.index });
  }
}
