import { PerspectiveCamera, Vector3 } from 'three';
import { describe, expect, it } from 'vitest';
import { frameBox } from '../../src/view/cameraFraming';

/** Every corner of the box projected by a camera at `pose`: inside the view (|ndc| <= 1). */
function cornersInView(min: number[], max: number[], fov: number, aspect: number): number {
  const pose = frameBox(min, max, fov, aspect);
  const camera = new PerspectiveCamera(fov, aspect, 0.01, 1e6);
  camera.position.set(...pose.position);
  camera.lookAt(new Vector3(...pose.target));
  camera.updateMatrixWorld();
  let worst = 0;
  for (let k = 0; k < 8; k++) {
    const corner = [0, 1, 2].map((i) => ((k >> i) & 1 ? max[i] : min[i]));
    const v = new Vector3(corner[0], corner[1], corner[2]).project(camera);
    worst = Math.max(worst, Math.abs(v.x), Math.abs(v.y));
  }
  return worst;
}

describe('frameBox', () => {
  it('shows every corner of the box, wide or tall view, small or large box', () => {
    for (const aspect of [0.5, 1, 16 / 9]) {
      for (const [min, max] of [
        [
          [-2, -2, -2],
          [2, 2, 2],
        ],
        [
          [0, 0, 0],
          [100, 100, 100],
        ],
        [
          [-3, -2, 0],
          [3, 2, 6],
        ],
      ]) {
        const worst = cornersInView(min, max, 45, aspect);
        expect(worst).toBeLessThanOrEqual(1);
        expect(worst).toBeGreaterThan(0.5); // and not lost in the distance
      }
    }
  });

  it('looks at the centre and refuses a bad aspect', () => {
    expect(frameBox([0, 0, 0], [2, 4, 6], 45, 1).target).toEqual([1, 2, 3]);
    expect(() => frameBox([0, 0, 0], [1, 1, 1], 45, 0)).toThrow(/aspect must be > 0, got 0/);
  });
});
