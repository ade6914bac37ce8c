/**
 * The legends of the view's colours: the speed legend of the streamlines (a gradient bar from 0
 * to the fastest speed drawn), and the flow view's (FlowLegend), a row for the lines and one for
 * the scalar slice, each with its scalar, range and ramp.
 */
import type { Polyline } from '../api/types';
import { RAMPS, type RampName, SPEED_RAMP } from './colormap';

/** Fastest speed over `lines` (0 when there are none). */
export function maxSpeed(lines: readonly Polyline[]): number {
  let m = 0;
  for (const line of lines) for (const s of line.speeds) if (s > m) m = s;
  return m;
}

export function rampCss(ramp: RampName = 'speed'): string {
  const colors = ramp === 'speed' ? SPEED_RAMP : RAMPS[ramp];
  const stops = colors.map(
    ([r, g, b], i) =>
      `rgb(${Math.round(r * 255)} ${Math.round(g * 255)} ${Math.round(b * 255)}) ` +
        `${(100 * i) / (colors.length - 1)}%`,
  );
  return `linear-gradient(to right, ${stops.join(', ')})`;
}

/** A legend number: three significant digits, '–' when there is no range. */
export const legendNumber = (x: number): string =>
  Number.isFinite(x) ? Number(x.toPrecision(3)).toString() : '–';

/** What one row of the flow legend shows. */
export interface LegendRow {
  readonly label: string;
  readonly range: readonly [number, number];
  readonly ramp: RampName;
  /** Its title (the row's tooltip). */
  readonly tooltip: string;
}

/** One row: title, low end, ramp, high end; written only when it changes. */
class LegendRowView {
  readonly element = document.createElement('div');
  private readonly title = document.createElement('span');
  private readonly low = document.createElement('span');
  private readonly bar = document.createElement('span');
  private readonly high = document.createElement('span');
  private shown = '';

  constructor(kind: string) {
    this.element.className = 'legend-row';
    this.element.dataset.legend = kind;
    this.bar.className = 'legend-bar';
    this.high.className = 'legend-max';
    this.low.className = 'legend-min';
    this.element.append(this.title, this.low, this.bar, this.high);
    this.element.hidden = true;
  }

  set(row: LegendRow | null): void {
    const key = row ? JSON.stringify(row) : '';
    if (key === this.shown) return;
    this.shown = key;
    this.element.hidden = row === null || !(row.range[1] > row.range[0]);
    if (!row) return;
    this.title.textContent = row.label;
    this.low.textContent = legendNumber(row.range[0]);
    this.high.textContent = legendNumber(row.range[1]);
    this.bar.style.background = rampCss(row.ramp);
    this.element.title = row.tooltip;
    this.element.dataset.scalar = row.label;
  }
}

/**
 * The flow view's legend: the streamlines' colouring (speed from 0 to the fastest point drawn,
 * or the flow view's scalar over its range) and the scalar slice's, each its own row; hidden
 * while neither has a range.
 */
export class FlowLegend {
  private readonly lines = new LegendRowView('lines');
  private readonly slice = new LegendRowView('slice');

  constructor(private readonly root: HTMLElement) {
    root.classList.add('flow-legend');
    root.append(this.lines.element, this.slice.element);
    this.update();
  }

  setLines(row: LegendRow | null): void {
    this.lines.set(row);
    this.update();
  }

  setSlice(row: LegendRow | null): void {
    this.slice.set(row);
    this.update();
  }

  private update(): void {
    const hidden = this.lines.element.hidden && this.slice.element.hidden;
    if (this.root.hidden !== hidden) this.root.hidden = hidden;
  }
}

export class SpeedLegend {
  private readonly high: HTMLElement;

  constructor(private readonly root: HTMLElement) {
    root.title = 'Streamline colour: speed |u| relative to the fastest point drawn';
    const title = document.createElement('span');
    title.textContent = 'speed';
    const low = document.createElement('span');
    low.textContent = '0';
    const bar = document.createElement('span');
    bar.className = 'legend-bar';
    bar.style.background = rampCss();
    this.high = document.createElement('span');
    this.high.className = 'legend-max';
    root.append(title, low, bar, this.high);
    this.set([]);
  }

  set(lines: readonly Polyline[]): void {
    const m = maxSpeed(lines);
    const text = m > 0 ? Number(m.toPrecision(3)).toString() : '–';
    // written only when it changes: a drag sets it for every batch
    if (this.high.textContent !== text) this.high.textContent = text;
    if (this.root.hidden !== (m === 0)) this.root.hidden = m === 0;
  }
}
