import type { Command } from '../history';
import { type Particle, type Vec, withParticles, zeroJet } from '../scene';
import type { SceneModel } from '../sceneModel';

export interface ParticleTemplate {
  sigma: number;
  momentum: Vec;
}

/**
 * The walking skeleton's one edit: put the scene's single 0-jet at `position`
 * (adding it when the scene has none, moving the first one otherwise).
 */
export class PlaceParticleCommand implements Command {
  static readonly TYPE = 'placeParticle';
  readonly type = PlaceParticleCommand.TYPE;
  private before: Particle[] | null = null;

  constructor(
    private readonly model: SceneModel,
    readonly position: Vec,
    readonly template: ParticleTemplate,
  ) {
    if (position.length !== model.scene.dim) {
      throw new RangeError(`position must have ${model.scene.dim} coordinates, got ${position.length}`);
    }
  }

  execute(): void {
    const scene = this.model.scene;
    this.before = scene.particles;
    const [first, ...rest] = scene.particles;
    const placed = first
      ? { ...first, position: [...this.position] as Vec }
      : zeroJet(this.position, this.template.sigma, this.template.momentum);
    this.model.replace(withParticles(scene, [placed, ...rest]));
  }

  undo(): void {
    if (this.before === null) throw new Error('placeParticle: undo before execute');
    this.model.replace(withParticles(this.model.scene, this.before));
  }

  toJSON(): { type: string; position: Vec; template: ParticleTemplate } {
    return { type: this.type, position: [...this.position] as Vec, template: this.template };
  }

  static fromJSON(model: SceneModel, json: { position: Vec; template: ParticleTemplate }): PlaceParticleCommand {
    return new PlaceParticleCommand(model, json.position, json.template);
  }
}
