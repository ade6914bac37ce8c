import {
  AxesHelper,
  BufferAttribute,
  BufferGeometry,
  Color,
  GridHelper,
  LineBasicMaterial,
  LineSegments,
} from 'three';
import { mergeGeometries } from 'three/examples/jsm/utils/BufferGeometryUtils.js';

export interface BoxBounds {
  readonly min: readonly number[];
  readonly max: readonly number[];
}

/** The 4 sides of the unit square as (i0, j0, i1, j1) corner pairs, in drawing order. */
const SQUARE_SIDES = [
  [0, 0, 1, 0],
  [1, 0, 1, 1],
  [1, 1, 0, 1],
  [0, 1, 0, 0],
];

/** The 12 edges of a box (a rectangle's 4 when 2D) as segment endpoint pairs, xyz. */
export function boxEdges({ min, max }: BoxBounds): number[] {
  const z0 = min[2] ?? 0;
  const z1 = max[2] ?? 0;
  const corner = (i: number, j: number, k: number) => [
    i ? max[0] : min[0],
    j ? max[1] : min[1],
    k ? z1 : z0,
  ];
  const edges: number[] = [];
  const ks = min.length === 3 ? [0, 1] : [0];
  for (const k of ks) {
    for (const [i0, j0, i1, j1] of SQUARE_SIDES)
      edges.push(...corner(i0, j0, k), ...corner(i1, j1, k));
  }
  // the vertical edges join the square's corners
  if (min.length === 3) {
    for (const [i, j] of SQUARE_SIDES) edges.push(...corner(i, j, 0), ...corner(i, j, 1));
  }
  return edges;
}

const BOUNDS = new Color(0x3a4660);
const GRID_DIVISIONS = 12;

/** The bounds box's edges as a line-segment geometry coloured BOUNDS. */
function boundsGeometry(bounds: BoxBounds): BufferGeometry {
  const positions = new Float32Array(boxEdges(bounds));
  const colors = new Float32Array(positions.length);
  for (let i = 0; i < colors.length; i += 3) BOUNDS.toArray(colors, i);
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(positions, 3));
  geometry.setAttribute('color', new BufferAttribute(colors, 3));
  return geometry;
}

/** A helper's geometry moved to where the helper stands (its own transform baked in). */
function placed(helper: GridHelper | AxesHelper): BufferGeometry {
  helper.updateMatrix();
  const geometry = helper.geometry.clone().applyMatrix4(helper.matrix);
  helper.dispose();
  return geometry;
}

/**
 * The scene's bounds box and, in 3D, the ground grid, the drawing-plane grid at z = `planeZ` and
 * the axes at the box's low corner: one line set with vertex colours. On SwiftShader each draw call
 * costs the GPU process a fixed time (about 0.2 ms beyond the first, bench/bench_drawcalls.mjs), so
 * these four static guides are one draw.
 */
export class GuideLayer {
  readonly object = new LineSegments(
    new BufferGeometry(),
    new LineBasicMaterial({ vertexColors: true, toneMapped: false }),
  );

  constructor() {
    this.object.name = 'guides';
  }

  set(dim: 2 | 3, bounds: BoxBounds, planeZ: number): void {
    // at equal depth the later line wins (depth test less-or-equal): the box's edges over the
    // grid lines that lie on them, the axes over the box
    const parts: BufferGeometry[] = [];
    if (dim === 3) {
      const { min, max } = bounds;
      const ground = new GridHelper(
        Math.max(max[0] - min[0], max[2] - min[2]),
        GRID_DIVISIONS,
        0x2c3a55,
        0x1c2436,
      );
      ground.position.set((min[0] + max[0]) / 2, min[1], (min[2] + max[2]) / 2);
      const plane = new GridHelper(
        Math.max(max[0] - min[0], max[1] - min[1]),
        GRID_DIVISIONS,
        0x3b4a2c,
        0x232c1c,
      );
      plane.rotation.x = Math.PI / 2;
      plane.position.set((min[0] + max[0]) / 2, (min[1] + max[1]) / 2, planeZ);
      const axes = new AxesHelper(1);
      axes.position.set(min[0], min[1], min[2]);
      parts.push(placed(ground), placed(plane), boundsGeometry(bounds), placed(axes));
    } else {
      parts.push(boundsGeometry(bounds));
    }
    const merged = mergeGeometries(parts);
    for (const part of parts) part.dispose();
    this.object.geometry.dispose();
    this.object.geometry = merged;
  }

  dispose(): void {
    this.object.geometry.dispose();
    (this.object.material as LineBasicMaterial).dispose();
  }
}
