import { describe, expect, it } from 'vitest';
import type { StorageLike } from '../../src/model/autosave';
import { CAMERA_KEY, CameraMemory, readPose } from '../../src/interaction/cameraMemory';
import { emptyScene } from '../../src/model/document';

class MemoryStorage implements StorageLike {
  readonly items = new Map<string, string>();
  getItem(key: string): string | null {
    return this.items.get(key) ?? null;
  }
  setItem(key: string, value: string): void {
    this.items.set(key, value);
  }
  removeItem(key: string): void {
    this.items.delete(key);
  }
}

const pose = { position: [4, 5, 6], target: [0, 1, 0] } as const;

describe('CameraMemory', () => {
  it('gives the pose back for the same 3D scene only', () => {
    const storage = new MemoryStorage();
    const scene = emptyScene(3);
    new CameraMemory(storage).save(scene, pose);
    expect(new CameraMemory(storage).recall(scene)).toEqual(pose);
    const bigger = emptyScene(3, { min: [0, 0, 0], max: [100, 100, 100] });
    expect(new CameraMemory(storage).recall(bigger)).toBeNull();
    expect(new CameraMemory(storage).recall(emptyScene(2))).toBeNull();
  });

  it('keeps nothing for 2D and drops what it cannot read', () => {
    const storage = new MemoryStorage();
    new CameraMemory(storage).save(emptyScene(2), pose);
    expect(storage.items.size).toBe(0);
    storage.items.set(CAMERA_KEY, 'not json');
    expect(new CameraMemory(storage).recall(emptyScene(3))).toBeNull();
  });

  it('reads back a stored pose or nothing', () => {
    expect(readPose(JSON.parse(JSON.stringify(pose)))).toEqual(pose);
    for (const bad of [null, 'x', { position: [1, 2], target: [0, 0, 0] }, { position: [1, 2, 3] }])
      expect(readPose(bad)).toBeNull();
  });
});
