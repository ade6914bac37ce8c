/**
 * The Export dialog's logic without DOM: target hosts and the format and axis preset each picks,
 * default and resampled resolutions, and the request with its errors, warnings and notes
 * (Unreal's 128 limit and half floats, Unity's "Signed" encoding, VDB availability, job size).
 */
import type { JetfieldScene } from '../../model/generated/scene';
import type {
  AxisPreset,
  ExportFormat,
  ExportFormats,
  ExportRequest,
  FormatId,
  PresetId,
} from '../../api/exportsClient';

export interface ExportTarget {
  readonly id: string;
  readonly label: string;
  readonly format: FormatId;
  readonly preset: PresetId;
}

/** Target hosts, in the order the dialog lists them. */
export const TARGETS: readonly ExportTarget[] = [
  { id: 'unreal', label: 'Unreal Engine — vector field (FGA)', format: 'fga', preset: 'unreal' },
  { id: 'unity', label: 'Unity VFX Graph — vector field (VF)', format: 'vf', preset: 'unity' },
  { id: 'houdini', label: 'Houdini — OpenVDB', format: 'vdb', preset: 'houdini' },
  { id: 'blender', label: 'Blender — OpenVDB', format: 'vdb', preset: 'blender' },
  { id: 'paraview', label: 'ParaView — VTK ImageData (VTI)', format: 'vti', preset: 'identity' },
  { id: 'numpy', label: 'NumPy — archive (NPZ)', format: 'npz', preset: 'identity' },
  { id: 'particles-csv', label: 'Particles — point list (CSV)', format: 'csv', preset: 'identity' },
  {
    id: 'particles-json',
    label: 'Particles — point list (JSON)',
    format: 'json',
    preset: 'identity',
  },
  {
    id: 'guides-obj',
    label: 'Streamlines — guide curves (OBJ)',
    format: 'obj',
    preset: 'identity',
  },
  {
    id: 'guides-ply',
    label: 'Streamlines — guide curves (PLY)',
    format: 'ply',
    preset: 'identity',
  },
];

/** Unreal's limit per axis. */
export const FGA_MAX_SIZE = 128;
/** Largest finite half float (what Unreal stores FGA values as). */
export const HALF_MAX = 65504;
/** Samples along the longest axis of the default grid. */
export const DEFAULT_LONGEST = 64;

export interface ExportChoice {
  readonly target: ExportTarget;
  readonly preset: PresetId;
  readonly resolution: readonly number[];
  /** null: the scene's bounds. */
  readonly bounds: { readonly min: readonly number[]; readonly max: readonly number[] } | null;
  readonly normalize: boolean;
}

export type MessageLevel = 'error' | 'warning' | 'note';
export type MessageCode =
  | 'unavailable'
  | 'resolution'
  | 'too-many-voxels'
  | 'max-size'
  | 'bounds'
  | 'fga-size'
  | 'half-float'
  | 'unity-signed'
  | 'slice-2d'
  | 'job';

export interface PlanMessage {
  readonly level: MessageLevel;
  readonly code: MessageCode;
  readonly text: string;
}

export interface ExportPlan {
  /** The request to send, or null when an error forbids the export. */
  readonly request: ExportRequest | null;
  readonly messages: readonly PlanMessage[];
  readonly format: ExportFormat | undefined;
  readonly preset: AxisPreset | undefined;
  /** Voxels of the grid (0 for particle lists). */
  readonly voxels: number;
  /** Whether the server will run it as a background job. */
  readonly asJob: boolean;
}

export function targetById(id: string): ExportTarget {
  const target = TARGETS.find((t) => t.id === id);
  if (target === undefined) throw new RangeError(`unknown export target ${JSON.stringify(id)}`);
  return target;
}

/** Longest axis gets `longest` samples, the others proportionally fewer (at least 2). */
export function defaultResolution(
  bounds: JetfieldScene['bounds'],
  longest: number = DEFAULT_LONGEST,
): number[] {
  const extents = bounds.min.map((lo, i) => bounds.max[i] - lo);
  const biggest = Math.max(...extents);
  return extents.map((e) => Math.max(2, Math.round((longest * e) / biggest)));
}

/** Scale every axis by the same factor so that the largest is at most `max` (aspect kept). */
export function resampleTo(resolution: readonly number[], max: number): number[] {
  const largest = Math.max(...resolution);
  if (largest <= max) return [...resolution];
  return resolution.map((n) => Math.min(max, Math.max(1, Math.round((n * max) / largest))));
}

/** "host x, y, z = our x, z, y" from a preset's axis map. */
export function describeAxes(preset: AxisPreset): string {
  const scale =
    preset.lengthScale === 1 ? '' : `, lengths ×${preset.lengthScale} (${preset.units})`;
  return (
    `host (x, y, z) = our (${preset.axisMap.join(', ')}); ` +
    `${preset.upAxis.toUpperCase()}-up, ` +
    `${preset.handedness}-handed${scale}`
  );
}

function boundsErrors(bounds: NonNullable<ExportChoice['bounds']>, d: number): string | null {
  if (bounds.min.length !== d || bounds.max.length !== d)
    return `custom bounds need ${d} numbers for min and for max`;
  for (let i = 0; i < d; i += 1) {
    const lo = bounds.min[i];
    const hi = bounds.max[i];
    if (!Number.isFinite(lo) || !Number.isFinite(hi))
      return `custom bounds on axis ${'xyz'[i]} must be numbers`;
    if (!(lo < hi))
      return `custom bounds: max ${hi} is not greater than min ${lo} on axis ${'xyz'[i]}`;
  }
  return null;
}

/** Check a choice against the scene and the server's formats; build the request when allowed. */
export function planExport(
  choice: ExportChoice,
  scene: JetfieldScene,
  formats: ExportFormats,
): ExportPlan {
  const messages: PlanMessage[] = [];
  const add = (level: MessageLevel, code: MessageCode, text: string) =>
    messages.push({ level, code, text });
  const format = formats.formats.find((f) => f.id === choice.target.format);
  const preset = formats.presets.find((p) => p.id === choice.preset);
  const d = scene.dim;
  let voxels = 0;
  if (format === undefined)
    add('error', 'unavailable', `this server does not offer ${choice.target.format} export`);
  else if (!format.available)
    add('error', 'unavailable', `${format.label} is unavailable on this server: ${format.reason}`);

  const grid = format === undefined || format.kind === 'grid';
  if (grid) {
    const res = choice.resolution;
    const valid =
      res.length === d &&
      res.every((n) => Number.isInteger(n) && n >= 1 && n <= formats.maxResolution);
    if (!valid) {
      add(
        'error',
        'resolution',
        `resolution needs ${d} whole numbers from 1 to ${formats.maxResolution}, got ` +
          `${res.join(' × ') || 'none'}`,
      );
    } else {
      voxels = res.reduce((a, b) => a * b, 1);
      const largest = Math.max(...res);
      if (voxels > formats.maxVoxels)
        add(
          'error',
          'too-many-voxels',
          `${voxels} voxels is more than the server samples (${formats.maxVoxels})`,
        );
      if (format?.id === 'fga' && largest > FGA_MAX_SIZE) {
        add(
          'warning',
          'fga-size',
          `FGA size ${res.join(' × ')} exceeds Unreal's limit of ${FGA_MAX_SIZE} per axis: ` +
            `Unreal ` +
            `will refuse the file. Resample to at most ${FGA_MAX_SIZE}.`,
        );
      } else if (format?.maxSize != null && format.id !== 'fga' && largest > format.maxSize) {
        add(
          'error',
          'max-size',
          `${format.label} allows at most ${format.maxSize} samples per axis`,
        );
      }
      if (voxels > formats.jobThresholdVoxels && voxels <= formats.maxVoxels) {
        add(
          'note',
          'job',
          `${voxels.toLocaleString('en-US')} voxels: the export runs as a background job with ` +
            `progress and Cancel`,
        );
      }
    }
    if (choice.bounds !== null) {
      const problem = boundsErrors(choice.bounds, d);
      if (problem !== null) add('error', 'bounds', problem);
    }
    if (format?.id === 'fga') {
      add(
        'warning',
        'half-float',
        `Unreal stores FGA values as half floats (largest ${HALF_MAX}, about 3 significant ` +
          `digits): tick "Normalise" to keep the range safe; the report says when this field ` +
          `loses precision.`,
      );
    }
    if (format?.id === 'vf') {
      add(
        'note',
        'unity-signed',
        'In the VFX Graph, set the vector field block\'s encoding to "Signed": the file holds ' +
          'signed float data. VF stores no bounds: give the box to the Unity component.',
      );
    }
    if (format?.needs3D && d === 2)
      add(
        'note',
        'slice-2d',
        'This 2D scene is written as one Z slice at z = 0 with the z component 0.',
      );
  }

  const blocked = messages.some((m) => m.level === 'error');
  const request: ExportRequest | null = blocked
    ? null
    : {
        scene,
        format: choice.target.format,
        preset: choice.preset,
        normalize: choice.normalize,
        ...(grid ? { resolution: [...choice.resolution] } : {}),
        ...(grid && choice.bounds !== null
          ? { bounds: { min: [...choice.bounds.min], max: [...choice.bounds.max] } }
          : {}),
      };
  return {
    request,
    messages,
    format,
    preset,
    voxels,
    asJob: grid && voxels > formats.jobThresholdVoxels,
  };
}
