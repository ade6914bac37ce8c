import { describe, expect, it } from 'vitest';
import { brushMu, templateGradient } from '../../src/model/brushJet';
import { brushTimeline, scatterId } from '../../src/model/brushKeys';
import { StrokePreview } from '../../src/model/brushPreview';
import { scatterPositions, seededRandom } from '../../src/model/brushScatter';
import { JetField } from '../../src/model/jetField';
import { statesAt } from '../../src/model/keyframes';

const SCENERY = { dim: 2 as const, a: 1 };
/** A stroke along +x for 0.5 s, then along +y for 0.5 s, at 2 units a second. */
const corner = Array.from({ length: 21 }, (_, k) => {
  const t = 0.05 * k;
  return { t, position: t <= 0.5 ? [2 * t, 0] : [1, 2 * (t - 0.5)] };
});
const still = [{ id: 'p0', position: [0, 2], momentum: [1, 0], sigma: 0.5 }];
const stretchJet = { kind: '1-jet' as const, template: 'stretch' as const, strength: 1.2 };

describe('brushTimeline: a 1-jet', () => {
  it('every key carries the template mu, turned with the stroke at that key', () => {
    const t = brushTimeline(corner, still, {
      blend: 1, sigma: 0.4, keyEvery: 0.1, scenery: SCENERY, particle: stretchJet,
    });  // prettier-ignore
    const muAt = brushMu(stretchJet, 0.4, SCENERY)!;
    const brush = (k: number) => t.keys[k].particles.find((p) => p.id === 'brush')!;
    expect(brush(1).mu).toEqual(muAt([1, 0]));
    expect(brush(t.keys.length - 2).mu).toEqual(muAt([0, 1]));
    // the particle's own gradient at its centre is the placed template
    const { mu, sigma } = brush(2);
    const o = [0, 0];
    const g = new JetField([{ position: o, momentum: o, mu, sigma }], { dim: 2, a: 1, tol: 0 })
      .sample(o).gradient;  // prettier-ignore
    const target = templateGradient('stretch', 1.2, 2, [1, 0]).flat();
    g.forEach((x, j) => expect(x).toBeCloseTo(target[j], 10));
    // the others hold no mu of their own; interpolation carries the brush's
    expect(t.keys[0].particles.find((p) => p.id === 'p0')).toEqual(still[0]);
    expect(statesAt(t, 0.15).find((s) => s.id === 'brush')!.mu).toEqual(muAt([1, 0]));
  });

  it('a 0-jet carries no mu', () => {
    const t = brushTimeline(corner, still, { blend: 1, sigma: 0.4, scenery: SCENERY });
    expect(t.keys.every((k) => k.particles.every((p) => p.mu === undefined))).toBe(true);
  });
});

describe('brushTimeline: a scatter', () => {
  const options = {
    blend: 0.5, sigma: 0.4, keyEvery: 0.1, scenery: SCENERY,
    scatter: { count: 5, radius: 0.3, seed: 7 },
  };  // prettier-ignore

  it('places N particles within the radius of the start, reproducibly by the seed', () => {
    const t = brushTimeline(corner, still, options);
    const first = t.keys[0].particles;
    const ids = first.map((p) => p.id);
    expect(ids).toEqual(['p0', 'brush', ...[0, 1, 2, 3, 4].map(scatterId)]);
    const start = first.find((p) => p.id === 'brush')!;
    for (const p of first.filter((s) => s.id.startsWith('scatter'))) {
      expect(Math.hypot(p.position[0] - start.position[0], p.position[1])).toBeLessThanOrEqual(0.3);
      expect(p.momentum).toEqual(start.momentum);
      expect(p.sigma).toBe(0.4);
    }
    expect(brushTimeline(corner, still, options)).toEqual(t);
    const reseeded = { ...options, scatter: { ...options.scatter, seed: 8 } };
    const other = brushTimeline(corner, still, reseeded);
    expect(other.keys[0].particles[2].position).not.toEqual(first[2].position);
    // every key holds the same particles
    for (const key of t.keys) expect(key.particles.map((p) => p.id)).toEqual(ids);
  });

  it('the scattered particles interact: their momenta change over the stroke', () => {
    const t = brushTimeline(corner, still, options);
    const last = t.keys[t.keys.length - 1].particles;
    const first = t.keys[0].particles;
    for (let j = 0; j < 5; j++) {
      const [a, b] = [first, last].map((ps) => ps.find((p) => p.id === scatterId(j))!);
      expect(Math.hypot(b.momentum[0] - a.momentum[0], b.momentum[1] - a.momentum[1]))
        .toBeGreaterThan(1e-3);  // prettier-ignore
      expect(Math.hypot(b.position[0] - a.position[0], b.position[1] - a.position[1]))
        .toBeGreaterThan(0.05);  // prettier-ignore
    }
  });

  it('scatters uniformly in the disc and refuses bad options by name', () => {
    const points = scatterPositions([1, 2], { count: 64, radius: 2, seed: 3 });
    const r = points.map((p) => Math.hypot(p[0] - 1, p[1] - 2));
    expect(Math.max(...r)).toBeLessThanOrEqual(2);
    // half the area lies beyond r = R / sqrt 2: not all crowded at the centre
    expect(r.filter((x) => x > 2 / Math.SQRT2).length).toBeGreaterThan(16);
    expect(scatterPositions([0, 0, 5], { count: 3, radius: 1, seed: 1 }).map((p) => p[2]))
      .toEqual([5, 5, 5]);  // prettier-ignore
    expect(seededRandom(4)()).toBe(seededRandom(4)());
    expect(() => scatterPositions([0, 0], { count: 2.5, radius: 1, seed: 1 })).toThrow('Scatter N');
    expect(() => scatterPositions([0, 0], { count: 2, radius: 0, seed: 1 })).toThrow('radius');
  });
});

describe('brushTimeline in 3D', () => {
  it('keys a 1-jet spinning about the drawing plane\'s normal and a scatter on that plane', () => {
    const stroke = corner.map((s) => ({ t: s.t, position: [...s.position, 0.7] }));
    const t = brushTimeline(stroke, [], {
      blend: 1, sigma: 0.5, scenery: { dim: 3, a: 1 },
      particle: { kind: '1-jet', template: 'spin-ccw', strength: 1 },
      scatter: { count: 2, radius: 0.4, seed: 2 },
    });  // prettier-ignore
    for (const key of t.keys) {
      const mu = key.particles[0].mu!;
      expect(mu[0][0] + mu[1][1] + mu[2][2]).toBeCloseTo(0, 12);
      expect(mu[1][0] - mu[0][1]).toBeGreaterThan(0);
      expect([mu[0][2], mu[2][0], mu[1][2], mu[2][1]].every((x) => Math.abs(x) < 1e-12))
        .toBe(true);  // prettier-ignore
    }
    for (const p of t.keys[0].particles.slice(1)) expect(p.position[2]).toBe(0.7);
  });
});

describe('StrokePreview', () => {
  it('moves the brushed particle and the scatter as the stroke is drawn', () => {
    const preview = new StrokePreview(corner[0], still, {
      blend: 1, sigma: 0.4, scenery: SCENERY, particle: stretchJet,
      scatter: { count: 3, radius: 0.3, seed: 7 },
    });  // prettier-ignore
    const placed = preview.scattered.map((p) => p.position);
    const scatter = { count: 3, radius: 0.3, seed: 7 };
    expect(placed).toEqual(scatterPositions(corner[0].position, scatter));
    for (const sample of corner.slice(1, 8)) preview.add(sample);
    expect(preview.brushed.position).toEqual(corner[7].position);
    expect(preview.brushed.momentum![0]).toBeCloseTo(2, 10);
    expect(preview.brushed.mu).toEqual(brushMu(stretchJet, 0.4, SCENERY)!([1, 0]));
    expect(preview.particles()).toHaveLength(1 + 1 + 3);
    preview.scattered.forEach((p, j) => {
      expect(p.position).not.toEqual(placed[j]);
      expect(p.momentum![0]).not.toBeCloseTo(2, 4); // started at the brush's 2, changed since
    });
  });
});
