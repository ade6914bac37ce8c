import {
  BufferGeometry,
  Color,
  ConeGeometry,
  CylinderGeometry,
  DynamicDrawUsage,
  InstancedMesh,
  Matrix4,
  MeshBasicMaterial,
  Quaternion,
  Vector3,
} from 'three';
import { mergeGeometries } from 'three/examples/jsm/utils/BufferGeometryUtils.js';
import type { ArrowSamples } from '../model/arrowGrid';
import { writeVertexRampColor } from './colormap';

/** One arrow of unit length along +y, centred on the origin (shaft 0.65, head 0.35), unit width. */
function arrowGeometry(): BufferGeometry {
  const shaft = new CylinderGeometry(0.07, 0.07, 0.65, 6, 1);
  shaft.translate(0, -0.5 + 0.325, 0);
  const head = new ConeGeometry(0.22, 0.35, 8, 1);
  head.translate(0, 0.5 - 0.175, 0);
  const merged = mergeGeometries([shaft, head]);
  shaft.dispose();
  head.dispose();
  return merged;
}

const UP = new Vector3(0, 1, 0);

/**
 * The arrow glyphs as one InstancedMesh: one instance per grid sample, length proportional to
 * speed, width a fixed fraction of the grid cell, colour by speed / max speed (the streamline
 * ramp). Rebuilt only when the samples change.
 */
export class ArrowLayer {
  private mesh: InstancedMesh;
  private capacity: number;
  private readonly geometry = arrowGeometry();
  private readonly material = new MeshBasicMaterial({
    color: 0xffffff,
    transparent: true,
    opacity: 0.85,
    depthWrite: false,
  });

  constructor(capacity = 1024) {
    this.capacity = capacity;
    this.mesh = this.make(capacity);
  }

  get object(): InstancedMesh {
    return this.mesh;
  }

  get count(): number {
    return this.object.count;
  }

  /** Show `samples` (null or empty hides the arrows). */
  set(samples: ArrowSamples | null): void {
    const n = samples?.count ?? 0;
    if (n > this.capacity) this.grow(n);
    const mesh = this.object;
    mesh.count = n;
    mesh.visible = n > 0;
    if (!samples || n === 0) return;
    const m = new Matrix4();
    const dir = new Vector3();
    const q = new Quaternion();
    const pos = new Vector3();
    const scale = new Vector3();
    const colors = mesh.instanceColor!.array as Float32Array; // allocated in make()
    const width = 0.6 * samples.cell;
    for (let k = 0; k < n; k++) {
      const speed = samples.speeds[k];
      dir.set(samples.vectors[3 * k], samples.vectors[3 * k + 1], samples.vectors[3 * k + 2]);
      const length = speed * samples.lengthPerSpeed;
      if (length > 0) q.setFromUnitVectors(UP, dir.normalize());
      else q.identity();
      pos.set(samples.positions[3 * k], samples.positions[3 * k + 1], samples.positions[3 * k + 2]);
      scale.set(length > 0 ? width : 0, length, length > 0 ? width : 0);
      mesh.setMatrixAt(k, m.compose(pos, q, scale));
      writeVertexRampColor(samples.maxSpeed > 0 ? speed / samples.maxSpeed : 0, colors, 3 * k);
    }
    mesh.instanceMatrix.needsUpdate = true;
    mesh.instanceColor!.needsUpdate = true;
  }

  dispose(): void {
    this.object.dispose();
    this.geometry.dispose();
    this.material.dispose();
  }

  private make(capacity: number): InstancedMesh {
    const mesh = new InstancedMesh(this.geometry, this.material, capacity);
    mesh.name = 'arrows';
    mesh.instanceMatrix.setUsage(DynamicDrawUsage);
    mesh.setColorAt(0, new Color(1, 1, 1)); // allocates instanceColor
    mesh.count = 0;
    mesh.visible = false;
    mesh.frustumCulled = false;
    mesh.renderOrder = 1;
    return mesh;
  }

  private grow(n: number): void {
    // InstancedMesh buffers have a fixed size: swap in a bigger mesh under the same parent
    const parent = this.object.parent;
    const old = this.object;
    this.capacity = Math.max(n, 2 * this.capacity);
    const next = this.make(this.capacity);
    this.mesh = next;
    if (parent) {
      parent.remove(old);
      parent.add(next);
    }
    old.dispose();
  }
}
