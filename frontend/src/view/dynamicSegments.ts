/**
 * What the layers whose line segments are rewritten every frame share (the flow grid, the
 * tracer trails): a LineSegments object made hidden and never culled (its extent changes with
 * every write), and a geometry over typed arrays the layer fills in place.
 */
import {
  BufferAttribute,
  BufferGeometry,
  DynamicDrawUsage,
  type LineBasicMaterial,
  LineSegments,
  type Points,
} from 'three';

/** A hidden LineSegments drawn at `renderOrder` with an empty geometry until the first write. */
export function dynamicSegments(
  material: LineBasicMaterial,
  name: string,
  renderOrder: number,
): LineSegments {
  const object = new LineSegments(new BufferGeometry(), material);
  object.name = name;
  object.frustumCulled = false;
  object.renderOrder = renderOrder;
  object.visible = false;
  return object;
}

/**
 * Give `object` a new geometry over `attributes` (name -> [array, item size]), each uploaded as
 * dynamic data, disposing the old one: what a layer does when its arrays outgrow the old ones.
 */
export function replaceGeometry(
  object: LineSegments | Points,
  attributes: Readonly<Record<string, readonly [Float32Array, number]>>,
): void {
  const geometry = new BufferGeometry();
  for (const [name, [array, itemSize]] of Object.entries(attributes))
    geometry.setAttribute(name, new BufferAttribute(array, itemSize).setUsage(DynamicDrawUsage));
  object.geometry.dispose();
  object.geometry = geometry;
}
