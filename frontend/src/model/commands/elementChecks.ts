/** Checks shared by the commands that insert or edit whole items: the item must stay valid. */
import type { JetfieldScene } from '../document';
import { checkScene } from '../sceneSemantics';
import { formatSceneErrors } from '../validateScene';

/**
 * Throw a RangeError naming the first schema or semantic error at or under `prefix` (a JSON
 * pointer).
 */
export function checkItemValid(scene: JetfieldScene, prefix: string, what: string): void {
  const result = checkScene(scene);
  if (result.ok) return;
  const mine = result.errors.filter((e) => e.path === prefix || e.path.startsWith(`${prefix}/`));
  if (mine.length > 0) throw new RangeError(`invalid ${what}: ${formatSceneErrors(mine)}`);
}

/** Throw a RangeError naming the first schema or semantic error under `/elements/<index>`. */
export function checkElementValid(scene: JetfieldScene, index: number): void {
  checkItemValid(scene, `/elements/${index}`, 'element');
}
