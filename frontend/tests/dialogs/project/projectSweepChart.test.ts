import type uPlot from 'uplot';
import { describe, expect, it } from 'vitest';
import type { SweepRow } from '../../../src/api/projectClient';
import { sweepChartData } from '../../../src/dialogs/project/projectReport';
import {
  chartOptions,
  restingIndex,
  sigmaTicks,
} from '../../../src/dialogs/project/projectSweepChart';

const row = (sigma: number, holdout: number): SweepRow => ({
  sigma,
  ratio: sigma / 0.5,
  holdoutError: holdout,
  trainError: 0.9 * holdout,
  condition: 10,
});

describe('sweep chart axes and legend', () => {
  const data = sweepChartData(
    [0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75].map((s, i) =>
      row(s, Math.abs(i - 6) + 1),
    ),
  );

  it('labels the x axis at the swept sigmas (at most six, the chosen one always)', () => {
    expect(data.sigma[data.chosen]).toBe(0.6);
    const ticks = sigmaTicks(data);
    expect(ticks.length).toBeLessThanOrEqual(7);
    expect(ticks).toContain(0.6);
    expect(ticks[0]).toBe(0.3);
    expect(ticks[ticks.length - 1]).toBe(0.75);
    const x = chartOptions(data, 600, 240).axes![0];
    const values = x.values as (u: uPlot, t: number[]) => string[];
    expect(values({} as uPlot, ticks)).toEqual(ticks.map((t) => String(t)));
    expect((x.splits as () => number[])()).toEqual(ticks);
  });

  it("shows the chosen point's values in the legend while the pointer is off the chart", () => {
    expect(restingIndex(data)).toBe(data.chosen);
    expect(restingIndex(sweepChartData([]))).toBeNull();
    const shown: (number | null | undefined)[] = [];
    const chart = {
      cursor: { idx: null as number | null },
      setLegend: (opts: { idx?: number }) => shown.push(opts.idx),
    };
    const hooks = chartOptions(data, 600, 240).hooks!;
    hooks.ready![0]!(chart as unknown as uPlot);
    chart.cursor.idx = 2; // hovering: uPlot's own legend values
    hooks.setCursor![0]!(chart as unknown as uPlot);
    chart.cursor.idx = null; // left the chart: back to the chosen point
    hooks.setCursor![0]!(chart as unknown as uPlot);
    expect(shown).toEqual([data.chosen, data.chosen]);
  });
});
