import { BufferAttribute, BufferGeometry, LineBasicMaterial, LineSegments } from 'three';

export interface BoxBounds {
  readonly min: readonly number[];
  readonly max: readonly number[];
}

/** The 12 edges of a box (a rectangle's 4 when 2D) as segment endpoint pairs, xyz. */
export function boxEdges({ min, max }: BoxBounds): number[] {
  const z0 = min[2] ?? 0;
  const z1 = max[2] ?? 0;
  const corner = (i: number, j: number, k: number) => [i ? max[0] : min[0], j ? max[1] : min[1], k ? z1 : z0];
  const edges: number[] = [];
  const ks = min.length === 3 ? [0, 1] : [0];
  for (const k of ks) {
    for (const [a, b] of [[[0, 0], [1, 0]], [[1, 0], [1, 1]], [[1, 1], [0, 1]], [[0, 1], [0, 0]]]) {
      edges.push(...corner(a[0], a[1], k), ...corner(b[0], b[1], k));
    }
  }
  if (min.length === 3) for (const [i, j] of [[0, 0], [1, 0], [1, 1], [0, 1]]) edges.push(...corner(i, j, 0), ...corner(i, j, 1));
  return edges;
}

/** The scene's bounding box as an outline. */
export class BoundsLayer {
  readonly object = new LineSegments(new BufferGeometry(), new LineBasicMaterial({ color: 0x3a4660 }));

  constructor() {
    this.object.name = 'bounds';
  }

  setBounds(bounds: BoxBounds): void {
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(new Float32Array(boxEdges(bounds)), 3));
    this.object.geometry.dispose();
    this.object.geometry = geometry;
  }

  dispose(): void {
    this.object.geometry.dispose();
    (this.object.material as LineBasicMaterial).dispose();
  }
}
