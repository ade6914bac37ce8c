/**
 * The Table 4.1 weights the user typed for a 3D particle, kept by the editor (not in the scene:
 * the scene stores only the matrix, and the nine templates are not independent, so different
 * weights give the same matrix). `recall` returns the weights that produced the particle's
 * current matrix; when none did (undo, a raw-matrix edit, a loaded scene) it reads the matrix
 * back with `decomposeTable3D`, so the table always sums to the matrix on screen.
 * Persisted with the autosave as a list parallel to the scene's particles (`toJSON`/`restore`).
 */
import type { AutosaveSidecar } from './autosave';
import { TEMPLATE_NAMES_3D } from './gradients';
import { checkMatrix, type Mat } from './particles';

export type TemplateName3D = (typeof TEMPLATE_NAMES_3D)[number];
export type Table3DWeights = Record<TemplateName3D, number>;

interface Entry {
  readonly weights: Table3DWeights;
  /** The (trace-free) matrix the weights were applied as. */
  readonly matrix: Mat;
}

/** Remembered (weights, matrix) pairs per particle: enough for a few undo steps. */
export const ENTRIES_PER_PARTICLE = 8;

export function zeroWeights(): Table3DWeights {
  return Object.fromEntries(TEMPLATE_NAMES_3D.map((n) => [n, 0])) as Table3DWeights;
}

/**
 * Weights whose sum of templates is the trace-free part of `matrix`: scale by Sxy and Syz (Sxz =
 * 0, as Sxy - Sxz + Syz = 0), each off-diagonal pair by a rotation plus a one-entry shear.
 */
export function decomposeTable3D(matrix: readonly (readonly number[])[]): Table3DWeights {
  const m = checkMatrix('matrix', matrix, 3);
  const t = (m[0][0] + m[1][1] + m[2][2]) / 3;
  const w = zeroWeights();
  w.Sxy = m[0][0] - t;
  w.Syz = -(m[2][2] - t);
  w.Rz = m[1][0];
  w.Sh1 = m[0][1] + m[1][0];
  w.Rx = m[2][1];
  w.Sh2 = m[1][2] + m[2][1];
  w.Ry = m[2][0];
  w.Sh3 = m[0][2] + m[2][0];
  for (const name of TEMPLATE_NAMES_3D) w[name] += 0; // no -0 in the panel
  return w;
}

const sameMatrix = (a: readonly (readonly number[])[], b: readonly (readonly number[])[]) => {
  const scale = 1 + Math.max(...a.flat().map(Math.abs));
  return a.every((row, i) => row.every((x, l) => Math.abs(x - b[i][l]) <= 1e-12 * scale));
};

function isWeights(value: unknown): value is Table3DWeights {
  if (typeof value !== 'object' || value === null) return false;
  return TEMPLATE_NAMES_3D.every((n) => Number.isFinite((value as Record<string, unknown>)[n]));
}

export class WeightMemory {
  private readonly entries = new Map<string, Entry[]>();

  /** Weights `weights` were applied to particle `key` as `matrix`. */
  remember(
    key: string,
    weights: Readonly<Table3DWeights>,
    matrix: readonly (readonly number[])[],
  ): void {
    const entry: Entry = { weights: { ...weights }, matrix: checkMatrix('matrix', matrix, 3) };
    const list = (this.entries.get(key) ?? []).filter((e) => !sameMatrix(e.matrix, entry.matrix));
    list.unshift(entry);
    this.entries.set(key, list.slice(0, ENTRIES_PER_PARTICLE));
  }

  /** The weights to show for particle `key` whose matrix is `matrix` (a fresh copy). */
  recall(key: string, matrix: readonly (readonly number[])[]): Table3DWeights {
    const hit = this.entries.get(key)?.find((e) => sameMatrix(e.matrix, matrix));
    return hit ? { ...hit.weights } : decomposeTable3D(matrix);
  }

  /** This memory as the autosave's sidecar: saved beside the scene, handed back on restore. */
  asSidecar(): AutosaveSidecar {
    return {
      save: (doc) => this.toJSON(doc.state.particleKeys),
      restore: (value, doc) => void this.restore(value, doc.state.particleKeys),
    };
  }

  /** The remembered entries of each particle, in scene order (null where none). */
  toJSON(particleKeys: readonly string[]): (Entry[] | null)[] {
    return particleKeys.map(
      (k) =>
        this.entries
          .get(k)
          ?.map((e) => ({ weights: { ...e.weights }, matrix: e.matrix.map((r) => [...r]) })) ??
        null,
    );
  }

  /**
   * Read back what `toJSON` wrote, for the particles now keyed `particleKeys`; malformed entries
   * are skipped.
   */
  restore(value: unknown, particleKeys: readonly string[]): number {
    this.entries.clear();
    if (!Array.isArray(value)) return 0;
    let restored = 0;
    value.slice(0, particleKeys.length).forEach((list, index) => {
      if (!Array.isArray(list)) return;
      const good: Entry[] = [];
      for (const e of list.slice(0, ENTRIES_PER_PARTICLE)) {
        try {
          if (isWeights(e?.weights))
            good.push({
              weights: { ...zeroWeights(), ...pick(e.weights) },
              matrix: checkMatrix('matrix', e.matrix, 3),
            });
        } catch {
          // a malformed matrix: skip the entry
        }
      }
      if (good.length) {
        this.entries.set(particleKeys[index], good);
        restored += 1;
      }
    });
    return restored;
  }
}

function pick(weights: Table3DWeights): Table3DWeights {
  return Object.fromEntries(TEMPLATE_NAMES_3D.map((n) => [n, weights[n]])) as Table3DWeights;
}
