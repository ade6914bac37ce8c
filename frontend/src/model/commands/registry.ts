/** Rebuild any document command from its JSON (the `type` field picks the class). */
import type { EditorDocument } from '../document';
import type { Command } from '../history';
import { AddElementCommand, type AddElementJSON } from './addElement';
import { AddParticleCommand, type AddParticleJSON } from './addParticle';
import { DuplicateCommand, type DuplicateJSON } from './duplicate';
import { MoveControlPointCommand, type MoveControlPointJSON } from './moveControlPoint';
import { MoveParticlesCommand, type MoveParticlesJSON } from './moveParticles';
import { RemoveElementsCommand, type RemoveElementsJSON } from './removeElements';
import { RemoveParticlesCommand, type RemoveParticlesJSON } from './removeParticles';
import { ReplaceSceneCommand, type ReplaceSceneJSON } from './replaceScene';
import { SetBoundsCommand, type SetBoundsJSON } from './setBounds';
import { SetElementPropertyCommand, type SetElementPropertyJSON } from './setElementProperty';
import { SetKernelACommand, type SetKernelAJSON } from './setKernelA';
import { SetParticlePropertyCommand, type SetParticlePropertyJSON } from './setParticleProperty';

export type CommandJSON =
  | AddParticleJSON
  | RemoveParticlesJSON
  | MoveParticlesJSON
  | DuplicateJSON
  | SetParticlePropertyJSON
  | AddElementJSON
  | RemoveElementsJSON
  | SetElementPropertyJSON
  | MoveControlPointJSON
  | SetKernelAJSON
  | SetBoundsJSON
  | ReplaceSceneJSON;

const READERS: {
  [K in CommandJSON['type']]: (
    doc: EditorDocument,
    json: Extract<CommandJSON, { type: K }>,
  ) => Command;
} = {
  addParticle: AddParticleCommand.fromJSON,
  removeParticles: RemoveParticlesCommand.fromJSON,
  moveParticles: MoveParticlesCommand.fromJSON,
  duplicate: DuplicateCommand.fromJSON,
  setParticleProperty: SetParticlePropertyCommand.fromJSON,
  addElement: AddElementCommand.fromJSON,
  removeElements: RemoveElementsCommand.fromJSON,
  setElementProperty: SetElementPropertyCommand.fromJSON,
  moveControlPoint: MoveControlPointCommand.fromJSON,
  setKernelA: SetKernelACommand.fromJSON,
  setBounds: SetBoundsCommand.fromJSON,
  replaceScene: ReplaceSceneCommand.fromJSON,
};

/** The command `json` describes, bound to `doc`; an unknown type is a RangeError. */
export function commandFromJSON(doc: EditorDocument, json: { type: string }): Command {
  const reader = (
    READERS as Record<string, ((d: EditorDocument, j: never) => Command) | undefined>
  )[json.type];
  if (!reader) throw new RangeError(`unknown command type ${JSON.stringify(json.type)}`);
  return reader(doc, json as never);
}

/** Every command type the registry knows. */
export const COMMAND_TYPES = Object.keys(READERS) as CommandJSON['type'][];
