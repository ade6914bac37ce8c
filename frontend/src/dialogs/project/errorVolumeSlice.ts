/**
 * Slices of a projection's error volume (the report's `errorVolume`), cut in the browser: any
 * axis, any index, no request. Every slice keeps the volume's colour scale (0 .. its largest
 * error), so two slices compare at a glance; the slice's own largest error is given apart.
 */
import { base64Bytes } from '../../api/http';
import type { AxisName, ErrorVolume, ScalarImage, SlicePlacement } from '../../api/projectClient';

/** The volume with its levels as bytes (C order, `[(i * ny + j) * nz + k]`). */
export interface DecodedErrorVolume extends Omit<ErrorVolume, 'levels'> {
  readonly levels: Uint8Array;
}

export interface ErrorVolumeSlice extends SlicePlacement {
  readonly image: ScalarImage;
  /** The largest error on this slice (8-bit, as sent). */
  readonly sliceMax: number;
  /** The field samples this slice holds across its axis: [first, last]. */
  readonly samples: readonly [number, number];
}

const AXES: readonly AxisName[] = ['x', 'y', 'z'];
const LEVELS = 255;

export function decodeErrorVolume(volume: ErrorVolume): DecodedErrorVolume {
  const levels = base64Bytes(volume.levels);
  const [nx, ny, nz] = volume.resolution;
  if (levels.length !== nx * ny * nz)
    throw new Error(`the error volume holds ${levels.length} bytes, not ${nx} × ${ny} × ${nz}`);
  return { ...volume, levels };
}

/** The field samples voxel `index` covers across axis `a`: [first, last]. */
export function voxelSamples(
  volume: DecodedErrorVolume,
  a: number,
  index: number,
): [number, number] {
  const block = volume.block[a];
  const n = volume.fieldResolution[a];
  return [index * block, Math.min(n, (index + 1) * block) - 1];
}

/** The coordinate of the centre of voxel `index` along axis `a` (samples are cell-centred). */
export function voxelCoordinate(volume: DecodedErrorVolume, a: number, index: number): number {
  const lo = volume.boundsMin[a];
  const h = (volume.boundsMax[a] - lo) / volume.fieldResolution[a];
  const [first, last] = voxelSamples(volume, a, index);
  return lo + ((first + last) / 2 + 0.5) * h;
}

/** The voxel that holds the field's middle sample across `axis` (the old error slice's z). */
export function middleIndex(volume: DecodedErrorVolume, axis: AxisName): number {
  const a = AXES.indexOf(axis);
  return Math.floor(Math.floor(volume.fieldResolution[a] / 2) / volume.block[a]);
}

/** The slice across `axis` at voxel `index` (clamped to the volume). */
export function errorVolumeSlice(
  volume: DecodedErrorVolume,
  axis: AxisName,
  index: number,
): ErrorVolumeSlice {
  const a = AXES.indexOf(axis);
  if (a < 0) throw new Error(`axis must be x, y or z, got ${String(axis)}`);
  const [, ny, nz] = volume.resolution;
  const count = volume.resolution[a];
  const k = Math.min(count - 1, Math.max(0, Math.round(Number.isFinite(index) ? index : 0)));
  const [u, v] = [0, 1, 2].filter((b) => b !== a);
  const width = volume.resolution[u];
  const height = volume.resolution[v];
  const stride = [ny * nz, nz, 1];
  const levels = new Array<number>(width * height);
  let top = 0;
  for (let iv = 0; iv < height; iv++) {
    for (let iu = 0; iu < width; iu++) {
      const level = volume.levels[k * stride[a] + iu * stride[u] + iv * stride[v]];
      levels[iv * width + iu] = level;
      if (level > top) top = level;
    }
  }
  const range = (b: number): [number, number] => [volume.boundsMin[b], volume.boundsMax[b]];
  return {
    axis: AXES[a],
    index: k,
    count,
    coordinate: voxelCoordinate(volume, a, k),
    uAxis: AXES[u],
    vAxis: AXES[v],
    uRange: range(u),
    vRange: range(v),
    image: { width, height, min: 0, max: volume.max, symmetric: false, levels },
    sliceMax: (top / LEVELS) * volume.max,
    samples: voxelSamples(volume, a, k),
  };
}

/** One sentence on the downsampling, or '' when every sample is sent. */
export function blockNote(
  volume: Pick<ErrorVolume, 'block' | 'resolution' | 'fieldResolution'>,
): string {
  if (volume.block.every((b) => b === 1)) return '';
  return (
    `Shown at ${volume.resolution.join(' × ')} of the field's ` +
    `${volume.fieldResolution.join(' × ')} samples: each pixel is the largest error of a ` +
    `${volume.block.join(' × ')} block.`
  );
}
