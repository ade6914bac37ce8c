import { describe, expect, it } from 'vitest';
import {
  defaultResolution,
  describeAxes,
  type ExportChoice,
  planExport,
  resampleTo,
  TARGETS,
  targetById,
} from '../../../src/dialogs/export/exportPlan';
import type { ExportFormats, FormatId } from '../../../src/api/exportsClient';
import { scene3d, VECTOR_SCENE } from '../fixtures';

function formats(overrides: { vdbAvailable?: boolean } = {}): ExportFormats {
  const grid = (id: FormatId, label: string, needs3D: boolean, maxSize: number | null = null) => ({
    id,
    extension: `.${id}`,
    label,
    kind: 'grid' as const,
    needs3D,
    maxSize,
    mediaType: 'application/octet-stream',
    available: true,
    reason: '',
    notes: '',
  });
  const vdbAvailable = overrides.vdbAvailable ?? true;
  return {
    formats: [
      grid('npz', 'NumPy archive', false),
      grid('fga', 'Unreal vector field (FGA)', true, 128),
      grid('vf', 'Unity VFX Graph vector field (VF)', true, 65535),
      {
        ...grid('vdb', 'OpenVDB (Houdini, Blender)', true),
        available: vdbAvailable,
        reason: vdbAvailable ? 'OpenVDB 10' : 'pyopenvdb is not installed',
      },
      grid('vti', 'VTK ImageData (ParaView)', false),
      { ...grid('csv', 'Particle point list (CSV)', false), kind: 'particles' as const },
      { ...grid('json', 'Particle point list (JSON)', false), kind: 'particles' as const },
    ],
    presets: (['identity', 'unreal', 'unity', 'houdini', 'blender'] as const).map((id) => ({
      id,
      description: id,
      upAxis: id === 'unreal' || id === 'blender' ? 'z' : 'y',
      handedness: id === 'unreal' || id === 'unity' ? 'left' : 'right',
      units: id === 'unreal' ? 'cm' : 'scene',
      gridName: id === 'houdini' ? 'vel' : 'velocity',
      lengthScale: id === 'unreal' ? 100 : 1,
      axisMap:
        id === 'unreal'
          ? ['x', 'z', 'y']
          : id === 'unity'
            ? ['-x', 'y', 'z']
            : id === 'blender'
              ? ['x', '-z', 'y']
              : ['x', 'y', 'z'],
    })),
    vdb: { available: vdbAvailable, reason: '' },
    jobThresholdVoxels: 64 ** 3,
    maxVoxels: 256 ** 3,
    maxResolution: 1024,
  };
}

function choice(
  target: string,
  resolution: number[],
  extra: Partial<ExportChoice> = {},
): ExportChoice {
  const t = targetById(target);
  return { target: t, preset: t.preset, resolution, bounds: null, normalize: false, ...extra };
}

const codes = (plan: ReturnType<typeof planExport>) =>
  plan.messages.map((m) => `${m.level}:${m.code}`);

describe('export targets', () => {
  it('map each host to its format and axis preset', () => {
    const map = Object.fromEntries(TARGETS.map((t) => [t.id, `${t.format}/${t.preset}`]));
    expect(map).toEqual({
      unreal: 'fga/unreal',
      unity: 'vf/unity',
      houdini: 'vdb/houdini',
      blender: 'vdb/blender',
      paraview: 'vti/identity',
      numpy: 'npz/identity',
      'particles-csv': 'csv/identity',
      'particles-json': 'json/identity',
      'guides-obj': 'obj/identity',
      'guides-ply': 'ply/identity',
    });
  });

  it('describes the axes of a preset', () => {
    const unreal = formats().presets.find((p) => p.id === 'unreal')!;
    expect(describeAxes(unreal)).toBe(
      'host (x, y, z) = our (x, z, y); Z-up, left-handed, lengths ×100 (cm)',
    );
  });
});

describe('planExport', () => {
  it('builds the request of a small NPZ export without warnings', () => {
    const plan = planExport(choice('numpy', [8, 6, 4], { normalize: true }), scene3d(), formats());
    expect(plan.messages).toEqual([]);
    expect(plan.asJob).toBe(false);
    expect(plan.voxels).toBe(192);
    expect(plan.request).toEqual({
      scene: scene3d(),
      format: 'npz',
      preset: 'identity',
      normalize: true,
      resolution: [8, 6, 4],
    });
  });

  it(
    'warns past 128 per axis for FGA, always notes half floats, and still allows the ' + 'export',
    () => {
      const plan = planExport(choice('unreal', [200, 64, 64]), scene3d(), formats());
      expect(codes(plan)).toEqual(['warning:fga-size', 'note:job', 'warning:half-float']);
      expect(plan.messages[0].text).toContain("exceeds Unreal's limit of 128 per axis");
      expect(plan.request?.preset).toBe('unreal');
      expect(codes(planExport(choice('unreal', [128, 32, 32]), scene3d(), formats()))).toEqual([
        'warning:half-float',
      ]);
    },
  );

  it('resamples to at most 128 keeping the aspect ratio', () => {
    const next = resampleTo([256, 128, 64], 128);
    expect(next).toEqual([128, 64, 32]);
    expect(Math.max(...resampleTo([300, 7, 129], 128))).toBeLessThanOrEqual(128);
    expect(resampleTo([300, 7, 129], 128).every((n) => n >= 1)).toBe(true);
    expect(resampleTo([10, 20], 128)).toEqual([10, 20]);
  });

  it('tells Unity users about the Signed encoding', () => {
    const plan = planExport(choice('unity', [16, 16, 16]), scene3d(), formats());
    expect(codes(plan)).toEqual(['note:unity-signed']);
    expect(plan.messages[0].text).toContain('"Signed"');
  });

  it('forbids VDB with the reason when the server cannot write it', () => {
    const plan = planExport(
      choice('houdini', [16, 16, 16]),
      scene3d(),
      formats({ vdbAvailable: false }),
    );
    expect(plan.request).toBeNull();
    expect(plan.messages[0]).toEqual({
      level: 'error',
      code: 'unavailable',
      text: 'OpenVDB (Houdini, Blender) is unavailable on this server: pyopenvdb is not installed',
    });
    expect(planExport(choice('blender', [16, 16, 16]), scene3d(), formats()).request?.preset).toBe(
      'blender',
    );
  });

  it('runs grids above the threshold as jobs and refuses grids above the maximum', () => {
    const atThreshold = planExport(choice('numpy', [64, 64, 64]), scene3d(), formats());
    expect(atThreshold.asJob).toBe(false);
    const job = planExport(choice('numpy', [65, 64, 64]), scene3d(), formats());
    expect(job.asJob).toBe(true);
    expect(codes(job)).toEqual(['note:job']);
    const huge = planExport(choice('numpy', [512, 512, 512]), scene3d(), formats());
    expect(huge.request).toBeNull();
    expect(codes(huge)).toContain('error:too-many-voxels');
  });

  it('refuses bad resolutions and bad custom bounds', () => {
    for (const resolution of [
      [8, 8],
      [8, 0, 8],
      [8, 2.5, 8],
      [8, Number.NaN, 8],
      [2000, 1, 1],
    ]) {
      expect(codes(planExport(choice('numpy', resolution), scene3d(), formats()))).toContain(
        'error:resolution',
      );
    }
    const flipped = planExport(
      choice('numpy', [8, 8, 8], { bounds: { min: [0, 0, 1], max: [1, 1, 0] } }),
      scene3d(),
      formats(),
    );
    expect(flipped.request).toBeNull();
    expect(flipped.messages[0].text).toBe(
      'custom bounds: max 0 is not greater than min 1 on axis z',
    );
    const custom = planExport(
      choice('numpy', [8, 8, 8], { bounds: { min: [0, 0, 0], max: [1, 2, 3] } }),
      scene3d(),
      formats(),
    );
    expect(custom.request?.bounds).toEqual({ min: [0, 0, 0], max: [1, 2, 3] });
  });

  it(
    'notes the Z slice of 2D scenes for 3D-only formats and sends particle lists without a ' +
      'grid',
    () => {
      expect(codes(planExport(choice('unity', [16, 16]), VECTOR_SCENE, formats()))).toEqual([
        'note:unity-signed',
        'note:slice-2d',
      ]);
      const particles = planExport(choice('particles-csv', []), VECTOR_SCENE, formats());
      expect(particles.messages).toEqual([]);
      expect(particles.request).toEqual({
        scene: VECTOR_SCENE,
        format: 'csv',
        preset: 'identity',
        normalize: false,
      });
    },
  );

  it('defaults to 64 samples on the longest axis, proportionally fewer on the others', () => {
    expect(defaultResolution({ min: [-2, -1, -1], max: [2, 1, 1] })).toEqual([64, 32, 32]);
    expect(defaultResolution({ min: [0, 0], max: [100, 1] })).toEqual([64, 2]);
  });
});
