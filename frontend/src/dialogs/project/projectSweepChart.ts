/**
 * The sigma sweep as one chart (thesis Figures 6.2-6.5): held-out and training error (left axis)
 * and the condition estimate (right axis) against sigma, all on log scales, with the chosen sigma
 * marked; the x axis labelled at the swept sigmas, the legend showing the chosen point's values
 * until the pointer is on the chart. Drawn by uPlot (small, canvas, log scales and two y axes
 * built in), loaded on first use: it reads `matchMedia` when imported, so it must not load where
 * there is none (jsdom tests).
 */
import type uPlot from 'uplot';
import type { SweepChartData } from './projectReport';
import { num } from './projectReport';

const COLORS = {
  holdout: '#7cc4ff',
  train: '#9aa5b8',
  condition: '#f4a261',
  chosen: '#ffd166',
  axis: '#9aa5b8',
  grid: '#2a3344',
};

/** A tick label; uPlot passes null for the log-scale ticks it leaves unlabelled. */
const tick = (value: number | null, format: (v: number) => string) =>
  typeof value === 'number' && Number.isFinite(value) ? format(value) : '';

/** At most this many labelled sigmas on the x axis. */
const MAX_X_TICKS = 6;

/**
 * The x axis's ticks: the swept sigmas themselves (a log axis inside one decade would get no
 * labelled tick from uPlot), every k-th one past MAX_X_TICKS, the chosen one always.
 */
export function sigmaTicks(data: SweepChartData): number[] {
  const n = data.sigma.length;
  const stride = Math.max(1, Math.ceil(n / MAX_X_TICKS));
  const picked = data.sigma.filter((_, i) => i % stride === 0 || i === n - 1);
  const chosen = data.chosen >= 0 ? data.sigma[data.chosen] : null;
  if (chosen !== null && !picked.includes(chosen)) picked.push(chosen);
  return picked.sort((a, b) => a - b);
}

/** The point the legend shows while the pointer is off the chart: the chosen sigma, or the last. */
export function restingIndex(data: SweepChartData): number | null {
  if (data.sigma.length === 0) return null;
  return data.chosen >= 0 ? data.chosen : data.sigma.length - 1;
}

/** uPlot's options for the data (exported for tests of the configuration). */
export function chartOptions(data: SweepChartData, width: number, height: number): uPlot.Options {
  const chosen = data.chosen >= 0 ? data.sigma[data.chosen] : null;
  const hasCondition = data.condition.some((c) => c !== null);
  const axis = {
    stroke: COLORS.axis,
    grid: { stroke: COLORS.grid, width: 1 },
    ticks: { stroke: COLORS.grid, width: 1 },
  };
  return {
    width,
    height,
    // x spans the swept sigmas (uPlot would round a log axis out to whole decades)
    scales: {
      x: { time: false, distr: 3, range: (_u, lo, hi) => [lo / 1.15, hi * 1.15] },
      err: { distr: 3 },
      ...(hasCondition ? { cond: { distr: 3 } } : {}),
    },
    legend: { show: true },
    axes: [
      {
        ...axis,
        label: 'sigma (world units)',
        splits: () => sigmaTicks(data),
        values: (_u, ticks) => ticks.map((t) => tick(t, (v) => num(v, 3))),
      },
      {
        ...axis,
        scale: 'err',
        label: 'relative error',
        values: (_u, ticks) => ticks.map((t) => tick(t, (v) => num(v, 2))),
      },
      ...(hasCondition
        ? [
            {
              ...axis,
              scale: 'cond',
              side: 1,
              label: 'condition estimate',
              grid: { show: false },
              values: (_u: uPlot, ticks: number[]) =>
                ticks.map((t) => tick(t, (v) => v.toExponential(0))),
            },
          ]
        : []),
    ],
    series: [
      { label: 'sigma', value: (_u, v) => num(v) },
      {
        label: 'held-out error',
        scale: 'err',
        stroke: COLORS.holdout,
        width: 2,
        points: { show: true, size: 6 },
        value: (_u, v) => num(v),
      },
      {
        label: 'training error',
        scale: 'err',
        stroke: COLORS.train,
        width: 1,
        dash: [5, 4],
        points: { show: true, size: 4 },
        value: (_u, v) => num(v),
      },
      ...(hasCondition
        ? [
            {
              label: 'condition',
              scale: 'cond',
              stroke: COLORS.condition,
              width: 1.5,
              points: { show: true, size: 4 },
              value: (_u: uPlot, v: number | null) => num(v),
            },
          ]
        : []),
    ],
    hooks: {
      // the legend reads the chosen point's values, not "-", until the pointer is on the chart
      ready: [(u: uPlot) => showResting(u, data)],
      setCursor: [
        (u: uPlot) => {
          if (u.cursor.idx === null || u.cursor.idx === undefined) showResting(u, data);
        },
      ],
      draw: [
        (u: uPlot) => {
          if (chosen === null) return;
          const x = u.valToPos(chosen, 'x', true);
          const ctx = u.ctx;
          ctx.save();
          ctx.strokeStyle = COLORS.chosen;
          ctx.setLineDash([3, 3]);
          ctx.lineWidth = 1.5 * devicePixelRatio;
          ctx.beginPath();
          ctx.moveTo(x, u.bbox.top);
          ctx.lineTo(x, u.bbox.top + u.bbox.height);
          ctx.stroke();
          ctx.fillStyle = COLORS.chosen;
          ctx.font = `${11 * devicePixelRatio}px sans-serif`;
          ctx.fillText(
            `chosen σ = ${num(chosen)}`,
            x + 4 * devicePixelRatio,
            u.bbox.top + 12 * devicePixelRatio,
          );
          ctx.restore();
        },
      ],
    },
  };
}

function showResting(u: uPlot, data: SweepChartData): void {
  const idx = restingIndex(data);
  if (idx !== null) u.setLegend({ idx });
}

/** The chart's data in uPlot's column layout (x first). */
export function chartColumns(data: SweepChartData): uPlot.AlignedData {
  const hasCondition = data.condition.some((c) => c !== null);
  return [data.sigma, data.holdout, data.train, ...(hasCondition ? [data.condition] : [])];
}

/** Draw the chart into `target` (replacing what it held); returns the chart to destroy later. */
export async function drawSweepChart(
  target: HTMLElement,
  data: SweepChartData,
  width: number,
  height = 240,
): Promise<uPlot> {
  const [{ default: UPlot }] = await Promise.all([
    import('uplot'),
    import('uplot/dist/uPlot.min.css'),
  ]);
  target.replaceChildren();
  return new UPlot(chartOptions(data, width, height), chartColumns(data), target);
}
