import { BufferAttribute, BufferGeometry, LineBasicMaterial, LineLoop } from 'three';
import type { Bounds } from '../model/scene';

/** The scene's bounding box as an outline. */
export class BoundsLayer {
  readonly object = new LineLoop(new BufferGeometry(), new LineBasicMaterial({ color: 0x3a4660 }));

  constructor() {
    this.object.name = 'bounds';
  }

  setBounds({ min, max }: Bounds): void {
    const corners = new Float32Array([min[0], min[1], 0, max[0], min[1], 0, max[0], max[1], 0, min[0], max[1], 0]);
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(corners, 3));
    this.object.geometry.dispose();
    this.object.geometry = geometry;
  }

  dispose(): void {
    this.object.geometry.dispose();
    (this.object.material as LineBasicMaterial).dispose();
  }
}
