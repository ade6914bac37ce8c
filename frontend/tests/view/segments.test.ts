import { Color, SRGBColorSpace } from 'three';
import { describe, expect, it } from 'vitest';
import {
  rampColor,
  SPEED_RAMP,
  VERTEX_RAMP_SIZE,
  VIEW_BACKGROUND,
  writeVertexRampColor,
} from '../../src/view/colormap';
import { lineStride, polylinesToSegments } from '../../src/view/segments';

/** The WebGL vertex colour (linear RGB) of ramp position `t`: its sRGB value decoded. */
function vertexColor(t: number): number[] {
  const c = new Color().setRGB(...rampColor(t), SRGBColorSpace);
  return [c.r, c.g, c.b];
}

/**
 * The table's error: half a step of 1/1023 on the steepest decoded channel (red near t = 1, slope
 * about 5.6 per unit t) is 2.7e-3.
 */
const TABLE_TOLERANCE = 3e-3;

const expectColor = (actual: ArrayLike<number>, expected: readonly number[]) =>
  expected.forEach((c, i) => expect(Math.abs(actual[i] - c)).toBeLessThan(TABLE_TOLERANCE));

describe('rampColor', () => {
  it('hits the ramp ends, clamps outside [0, 1] and maps NaN low', () => {
    expect(rampColor(0)).toEqual(SPEED_RAMP[0]);
    expect(rampColor(1)).toEqual(SPEED_RAMP[SPEED_RAMP.length - 1]);
    expect(rampColor(-2)).toEqual(SPEED_RAMP[0]);
    expect(rampColor(7)).toEqual(SPEED_RAMP[SPEED_RAMP.length - 1]);
    expect(rampColor(Number.NaN)).toEqual(SPEED_RAMP[0]);
  });

  it('interpolates linearly between control points', () => {
    const t = 0.5 / (SPEED_RAMP.length - 1); // halfway between stops 0 and 1
    const mid = rampColor(t);
    mid.forEach((c, i) => expect(c).toBeCloseTo((SPEED_RAMP[0][i] + SPEED_RAMP[1][i]) / 2, 12));
  });
});

/** WCAG's relative luminance of an sRGB colour (channels 0 .. 1). */
function luminance([r, g, b]: readonly number[]): number {
  const lin = (c: number) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
  return 0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b);
}

describe('the speed ramp against the view', () => {
  const background = [
    (VIEW_BACKGROUND >> 16) / 255,
    ((VIEW_BACKGROUND >> 8) & 255) / 255,
    (VIEW_BACKGROUND & 255) / 255,
  ];
  const contrast = (rgb: readonly number[]) =>
    (luminance(rgb) + 0.05) / (luminance(background) + 0.05);
  const samples = Array.from({ length: 101 }, (_, k) => rampColor(k / 100));

  it('keeps even the slowest lines visible on the background (contrast 2.5:1 or more)', () => {
    for (const rgb of samples) expect(contrast(rgb)).toBeGreaterThanOrEqual(2.5);
  });

  it('gets lighter all along, so that faster reads as brighter', () => {
    for (let k = 1; k < samples.length; k++)
      expect(luminance(samples[k])).toBeGreaterThan(luminance(samples[k - 1]));
  });
});

describe('writeVertexRampColor', () => {
  it('writes the ramp decoded to linear RGB, so that the sRGB output shows the legend ' +
      'colours', () => {
    const out = new Float32Array(6).fill(9);
    writeVertexRampColor(0, out, 0);
    writeVertexRampColor(1, out, 3);
    // three.js encodes its output to sRGB: what the canvas shows is the ramp stop the legend draws
    const shown = (at: number) =>
      new Color(out[at], out[at + 1], out[at + 2]).convertLinearToSRGB();
    [shown(0), shown(3)].forEach((c, k) => {
      const stop = SPEED_RAMP[k === 0 ? 0 : SPEED_RAMP.length - 1];
      expect([c.r, c.g, c.b].map((v, i) => Math.abs(v - stop[i])).every((d) => d < 1e-5)).toBe(
        true,
      );
    });
    // decoded: the slowest stop's red 0.207 is 0.035 linear (a raw sRGB value as linear drew
    // lighter)
    expect(out[0]).toBeLessThan(0.06);
  });

  it('follows the ramp between stops, clamps outside [0, 1], maps NaN low and writes only its ' +
      'three floats', () => {
    const out = new Float32Array(5).fill(9);
    for (const t of [0.1, 0.125, 0.37, 0.5, 0.81]) {
      writeVertexRampColor(t, out, 1);
      expectColor(out.subarray(1, 4), vertexColor(t));
    }
    expect([out[0], out[4]]).toEqual([9, 9]);
    writeVertexRampColor(-3, out, 1);
    expectColor(out.subarray(1, 4), vertexColor(0));
    writeVertexRampColor(Number.NaN, out, 1);
    expectColor(out.subarray(1, 4), vertexColor(0));
    writeVertexRampColor(4, out, 1);
    expectColor(out.subarray(1, 4), vertexColor(1));
    expect(VERTEX_RAMP_SIZE).toBeGreaterThanOrEqual(256);
  });
});

describe('polylinesToSegments', () => {
  it('emits k-1 segments per line with both endpoints, z = 0 in 2D', () => {
    const out = polylinesToSegments([
      {
        points: [
          [0, 0],
          [1, 0],
          [1, 1],
        ],
        speeds: [1, 2, 4],
      },
      { points: [[5, 5]], speeds: [1] },
      {
        points: [
          [-1, -1],
          [-2, -2],
        ],
        speeds: [0, 4],
      },
    ]);
    expect(out.lineCount).toBe(3);
    expect(out.vertexCount).toBe(6);
    expect(out.segmentCount).toBe(3);
    expect(Array.from(out.positions)).toEqual([
      0, 0, 0, 1, 0, 0, 1, 0, 0, 1, 1, 0, -1, -1, 0, -2, -2, 0,
    ]);
    // colour by speed / max speed (max = 4)
    const first = Array.from(out.colors.slice(0, 3));
    expectColor(first, vertexColor(0.25));
    const last = Array.from(out.colors.slice(15, 18));
    expectColor(last, vertexColor(1));
  });

  it('keeps z of 3D points and handles no lines', () => {
    expect(
      Array.from(
        polylinesToSegments([
          {
            points: [
              [0, 0, 1],
              [0, 0, 2],
            ],
            speeds: [0, 0],
          },
        ]).positions,
      ),
    ).toEqual([0, 0, 1, 0, 0, 2]);
    const empty = polylinesToSegments([]);
    expect([
      empty.lineCount,
      empty.vertexCount,
      empty.segmentCount,
      empty.positions.length,
    ]).toEqual([0, 0, 0, 0]);
  });
});

describe('polylinesToSegments into kept storage', () => {
  it('writes the used range of bigger arrays handed back, the same numbers as fresh arrays', () => {
    const lines = [
      {
        points: [
          [0, 0],
          [1, 0],
          [1, 1],
        ],
        speeds: [1, 2, 4],
      },
      {
        points: [
          [-1, -1],
          [-2, -2],
        ],
        speeds: [0, 4],
      },
    ];
    const kept = { positions: new Float32Array(40).fill(9), colors: new Float32Array(40).fill(9) };
    const asked: number[] = [];
    const out = polylinesToSegments(lines, (floats) => {
      asked.push(floats);
      return kept;
    });
    const fresh = polylinesToSegments(lines);
    expect(asked).toEqual([18]);
    expect(out.positions).toBe(kept.positions);
    expect(out.segmentCount).toBe(3);
    expect(Array.from(out.positions.slice(0, 18))).toEqual(Array.from(fresh.positions));
    expect(Array.from(out.colors.slice(0, 18))).toEqual(Array.from(fresh.colors));
    // beyond the used range: untouched
    expect(Array.from(out.positions.slice(18))).toEqual(new Array(22).fill(9));
  });
});

describe('polylinesToSegments with a level of detail', () => {
  it('draws segments between the kept vertices only, each line on its own, colours still against ' +
      'the whole set', () => {
    const arc = (n: number, r: number, speed: number) => ({
      points: Array.from({ length: n }, (_, k) => [
        r * Math.cos((Math.PI * k) / (n - 1)),
        r * Math.sin((Math.PI * k) / (n - 1)),
      ]),
      speeds: Array.from({ length: n }, () => speed),
    });
    const lines = [
      arc(400, 1, 1),
      { points: [[5, 5]], speeds: [1] },
      {
        points: [
          [0, 0],
          [1, 0],
          [2, 0],
        ],
        speeds: [2, 2, 2],
      },
    ];
    const full = polylinesToSegments(lines);
    const coarse = polylinesToSegments(lines, undefined, { tolerance: 1e-3, speedFraction: 0.01 });
    expect(coarse.vertexCount).toBe(full.vertexCount);
    expect(coarse.lineCount).toBe(3);
    // the straight line is one segment; the arc far fewer than 399 but more than a few
    expect(coarse.segmentCount).toBeLessThan(full.segmentCount / 4);
    expect(coarse.segmentCount).toBeGreaterThan(10);
    const p = coarse.positions;
    const segments = coarse.segmentCount;
    // consecutive segments of a line join (end of one = start of the next), the arc's ends are kept
    const arcSegments = segments - 1;
    for (let s = 0; s + 1 < arcSegments; s++) {
      for (let i = 0; i < 3; i++) expect(p[6 * s + 3 + i]).toBe(p[6 * (s + 1) + i]);
    }
    expect([p[0], p[1]]).toEqual([1, 0]);
    expect(p[6 * (arcSegments - 1) + 3]).toBeCloseTo(-1, 6);
    // every kept arc vertex lies on the circle, and no chord strays more than the tolerance inside
    // it
    for (let s = 0; s < arcSegments; s++) {
      const [ax, ay, bx, by] = [p[6 * s], p[6 * s + 1], p[6 * s + 3], p[6 * s + 4]];
      expect(Math.hypot(ax, ay)).toBeCloseTo(1, 6);
      expect(1 - Math.hypot((ax + bx) / 2, (ay + by) / 2)).toBeLessThanOrEqual(1e-3 + 1e-6);
    }
    // the straight line: (0,0) to (2,0); its colour is the ramp's top (speed 2 = the fastest)
    expect(Array.from(p.slice(6 * arcSegments, 6 * arcSegments + 6))).toEqual([0, 0, 0, 2, 0, 0]);
    expectColor(coarse.colors.subarray(6 * arcSegments), vertexColor(1));
    expectColor(coarse.colors, vertexColor(0.5));
  });
});

describe('lineStride', () => {
  it('is 1 without a budget or within it, and else the smallest power of two whose lines ' +
      'fit', () => {
    const perLine = [10, 10, 10, 10, 10, 10, 10, 10];
    expect(lineStride(perLine, 8, undefined)).toEqual({ stride: 1, segments: 80 });
    expect(lineStride(perLine, 8, 80)).toEqual({ stride: 1, segments: 80 });
    expect(lineStride(perLine, 8, 79)).toEqual({ stride: 2, segments: 40 }); // lines 0, 2, 4, 6
    expect(lineStride(perLine, 8, 40)).toEqual({ stride: 2, segments: 40 });
    // lines 0, 4 (3 is not tried)
    expect(lineStride(perLine, 8, 39)).toEqual({ stride: 4, segments: 20 });
  });

  it('takes the smallest that fits with the lines it picks, not what the average says', () => {
    // total 202, budget 2: the average says stride 101, but stride 2 picks lines 0 and 2 (2)
    expect(lineStride([1, 100, 1, 100], 4, 2)).toEqual({ stride: 2, segments: 2 });
    // stride 2 picks lines 0, 2, 4 (40 > 30); 4 picks 0, 4 (30)
    expect(lineStride([20, 0, 10, 15, 10, 5], 6, 30)).toEqual({ stride: 4, segments: 30 });
  });

  it('nests: the lines of a larger stride are among those of a smaller one, so a growing set ' +
      'does ' +
      'not swap lines', () => {
    const perLine = Array.from({ length: 40 }, (_, j) => 5 + (j % 7));
    const drawn = (budget: number, n: number) => {
      const { stride } = lineStride(perLine, n, budget);
      return new Set(Array.from({ length: n }, (_, j) => j).filter((j) => j % stride === 0));
    };
    // the same budget as the set grows batch by batch (10, 20, 40 lines)
    const sets = [10, 20, 40].map((n) => drawn(60, n));
    for (let k = 1; k < sets.length; k++) {
      const earlierLines = [...sets[k]].filter((j) => j < [10, 20, 40][k - 1]);
      expect(earlierLines.every((j) => sets[k - 1].has(j))).toBe(true);
    }
  });

  it('ends at one line when even the first is over the budget', () => {
    expect(lineStride([50, 50, 50], 3, 10)).toEqual({ stride: 4, segments: 50 });
    expect(lineStride([], 0, 10)).toEqual({ stride: 1, segments: 0 });
  });
});

describe('polylinesToSegments with a segment budget', () => {
  const straight = (y: number, n: number) => ({
    points: Array.from({ length: n }, (_, k) => [k + 0.1 * Math.sin(k), y]),
    speeds: Array.from({ length: n }, (_, k) => 1 + (k % 2)),
  });

  it('draws every k-th line whole once the simplified set is over the budget, and counts only ' +
      'those', () => {
    // 20 segments each, kept (speed zig-zag)
    const lines = Array.from({ length: 10 }, (_, j) => straight(j, 21));
    const detail = { tolerance: 1e-3, speedFraction: 0.01 };
    const all = polylinesToSegments(lines, undefined, detail);
    expect(all.segmentCount).toBe(200);
    expect(all.stride).toBe(1);
    const thinned = polylinesToSegments(lines, undefined, { ...detail, segmentBudget: 70 });
    // stride 2 would draw lines 0, 2, 4, 6, 8 (100 segments): 4 draws 0, 4, 8
    expect(thinned.stride).toBe(4);
    expect(thinned.segmentCount).toBe(60);
    expect(thinned.lineCount).toBe(10);
    expect(thinned.vertexCount).toBe(210);
    // the drawn lines are lines 0, k, 2k... with their own vertices, and the same colours as
    // unthinned
    const ys = new Set<number>();
    for (let v = 0; v < 2 * thinned.segmentCount; v++) ys.add(thinned.positions[3 * v + 1]);
    expect([...ys].sort((a, b) => a - b)).toEqual([0, 4, 8]);
    expect(Array.from(thinned.colors.slice(0, 6 * 20))).toEqual(
      Array.from(all.colors.slice(0, 6 * 20)),
    );
  });

  it('leaves a set within its budget as it is', () => {
    const lines = [straight(0, 11), straight(1, 11)];
    const out = polylinesToSegments(lines, undefined, {
      tolerance: 1e-3,
      speedFraction: 0.01,
      segmentBudget: 20,
    });
    expect(out.stride).toBe(1);
    expect(out.segmentCount).toBe(20);
    expect(polylinesToSegments(lines).stride).toBe(1);
  });
});
