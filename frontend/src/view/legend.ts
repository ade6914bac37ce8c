/**
 * The speed legend for the streamline colours: a gradient bar from 0 to the fastest speed drawn.
 */
import type { Polyline } from '../api/types';
import { SPEED_RAMP } from './colormap';

/** Fastest speed over `lines` (0 when there are none). */
export function maxSpeed(lines: readonly Polyline[]): number {
  let m = 0;
  for (const line of lines) for (const s of line.speeds) if (s > m) m = s;
  return m;
}

export function rampCss(): string {
  const stops = SPEED_RAMP.map(
    ([r, g, b], i) =>
      `rgb(${Math.round(r * 255)} ${Math.round(g * 255)} ${Math.round(b * 255)}) ` +
        `${(100 * i) / (SPEED_RAMP.length - 1)}%`,
  );
  return `linear-gradient(to right, ${stops.join(', ')})`;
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
