/**
 * "Bake into particles": an element replaced by the particles it generated, as solved (free,
 * with their solved momentum and matrix momentum, so the field stays the same), as one undo
 * step. The baked particles can then be tuned one by one.
 */
import { ReplaceSceneCommand } from '../model/commands/replaceScene';
import type { EditorDocument, JetfieldScene, Particle } from '../model/document';
import type { History } from '../model/history';

/** A solved generated particle as a free particle of the scene (no element, no id). */
export function bakedParticle(solved: Particle): Particle {
  const { element: _element, id: _id, targetVelocity: _v, targetGradient: _g, ...rest } = solved;
  const free: Particle = { ...rest, momentum: solved.momentum ?? solved.targetVelocity };
  if (free.order === 0) delete free.mu;
  return free;
}

/**
 * Replace the element `elementKey` by `solved` (its solved particles) in one undoable command,
 * and select the new particles. Refused (a RangeError naming the element) when there are none:
 * the element has not been solved yet.
 */
export function bakeElement(
  doc: EditorDocument,
  history: History,
  elementKey: string,
  solved: readonly Particle[],
): string[] {
  const element = doc.element(elementKey);
  if (solved.length === 0)
    throw new RangeError(
      `element "${element.id}" has no solved particles yet: wait for the solve, then bake`,
    );
  const { scene, particleKeys, elementKeys } = doc.state;
  const at = elementKeys.indexOf(elementKey);
  const bakedKeys = solved.map(() => doc.newKey('p'));
  const next: JetfieldScene = {
    ...scene,
    particles: [...scene.particles, ...solved.map(bakedParticle)],
    elements: scene.elements.filter((_, i) => i !== at),
  };
  history.execute(
    new ReplaceSceneCommand(doc, next, {
      label: `bake "${element.id}" into ${solved.length} particles`,
      particleKeys: [...particleKeys, ...bakedKeys],
      elementKeys: elementKeys.filter((_, i) => i !== at),
    }),
  );
  doc.select({ particles: bakedKeys });
  return bakedKeys;
}
